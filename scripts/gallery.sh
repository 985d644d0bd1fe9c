#!/usr/bin/env bash
# Renders the gallery of the lecture into docs/gallery/ and rewrites the README's gallery section
# (between the gallery markers) with each picture and the exact command that made it.
# Usage: scripts/gallery.sh [path/to/shade]   (make gallery builds it first)
set -euo pipefail
cd "$(dirname "$0")/.."
shade=${1:-build/release/shade}
out=docs/gallery
mkdir -p "$out"
section=$(mktemp)
trap 'rm -f "$section"' EXIT

# The command as a person types it: "shade" for the binary, special arguments quoted.
show() {
  local out="shade" a
  shift
  for a in "$@"; do
    if [[ $a =~ [^A-Za-z0-9_./=:,-] ]]; then out+=" '$a'"; else out+=" $a"; fi
  done
  echo "$out"
}

# entry TITLE FILE CAPTION -- COMMAND...: runs the command and records it.
entry() {
  local title=$1 file=$2 caption=$3
  shift 4
  echo "gallery: $file" >&2
  "$@" -q >/dev/null
  {
    echo "### $title"
    echo
    echo "![$title]($out/$file)"
    echo
    echo "$caption"
    echo
    echo '```sh'
    show "$@"
    echo '```'
    echo
  } >>"$section"
}
plot() {
  local title=$1 file=$2 caption=$3
  shift 4
  echo "gallery: $file" >&2
  "$@" >/dev/null
  printf '### %s\n\n![%s](%s)\n\n%s\n\n```sh\n%s\n```\n\n' "$title" "$title" "$out/$file" "$caption" "$(show "$@")" >>"$section"
}

g=scenes/gallery
entry "Lambert's cosine law" cosine_law.png "A white tile (kd = 1) under a directional light of intensity 1 at 0, 30, 60 and 75 degrees from the normal: its radiance is cos(theta) = 1, 0.87, 0.5, 0.26." -- \
  "$shade" grid $g/cosine_law.json --vary 'lights.0.direction=[0,-1,0],[0.5,-0.866,0],[0.866,-0.5,0],[0.966,-0.259,0]' -o $out/cosine_law.png
entry "Ambient light off and on" ambient.png "The global ambient term k_a L_a: without it the unlit side is black (point lights give high contrast); with it, a constant fake of indirect light." -- \
  "$shade" grid $g/sphere.json --vary ambient=0,0.15,0.4 -o $out/ambient.png
entry "Diffuse, diffuse + specular, diffuse + ambient" three_terms.png "The lecture's figure: Lambert alone, Lambert plus a Phong highlight, Lambert plus ambient." -- \
  "$shade" render $g/three_terms.json -o $out/three_terms.png
entry "Phong and Blinn-Phong highlights" phong_blinn.png "(r.v)^a against (n.h)^a at the same exponents: Blinn-Phong's highlight is wider; an exponent about 4 times larger matches Phong's (2 psi = phi)." -- \
  "$shade" grid $g/sphere.json --vary materials.m.model=phong,blinn-phong --vary materials.m.shininess=8,32,128 -o $out/phong_blinn.png
entry "Plain and energy-normalised lobes" normalized.png "The lecture's Blinn-Phong lobe (left) keeps its peak and loses energy as the exponent grows (8, 32, 128 down); the normalised lobe (right, \"normalized\": true: ks (a+2)(a+4)/(8 pi (2^(-a/2) + a)), the path tracer's BRDF) keeps the reflected energy, so a tighter highlight is brighter." -- \
  "$shade" grid $g/sphere.json --vary materials.m.normalized=false,true --vary materials.m.shininess=8,32,128 -o $out/normalized.png
entry "Flat, Gouraud and Phong shading" shading.png "The same coarse teapot (3 x 3 quads per patch): once per triangle, at the vertices, per pixel." -- \
  "$shade" grid scenes/coarse_teapot.json --vary render.shading=flat,gouraud,phong --width 320 --height 240 -o $out/shading.png
entry "A highlight Gouraud misses" gouraud_miss.png "A 2-triangle square under a near point light: the highlight lies between the vertices, so lighting only at the vertices (Gouraud) cannot show it." -- \
  "$shade" grid $g/gouraud_miss.json --vary render.shading=gouraud,phong -o $out/gouraud_miss.png
entry "Point-light attenuation" attenuation.png "1/(kc + kl d + kq d^2) with [kc, kl, kq] = constant, linear, inverse square, and a mix." -- \
  "$shade" grid $g/point_light.json --vary 'lights.0.attenuation=[1,0,0],[0,1,0],[0,0,1],[1,0.5,0.25]' -o $out/attenuation.png
entry "Spotlight cut-off and exponent" spot.png "Cut-off 15, 30, 45 degrees (columns) and exponent 0, 8, 64 (rows): 0 outside the cone, (cos theta_s)^exponent inside." -- \
  "$shade" grid $g/floor_light.json --vary lights.0.cutoff=15,30,45 --vary lights.0.exponent=0,8,64 -o $out/spot.png
entry "Dielectric and conductor Fresnel" fresnel_spheres.png "Mirror spheres in a uniform white environment, ray traced with one bounce, at -1 EV so the background is mid-grey: each pixel shows F(cos theta) times the background. Glass and water reflect 4% and 2% head-on and everything at grazing; metals keep their colour (measured eta + ik); the last is gold with the lecture's approximate conductor formula." -- \
  "$shade" grid $g/fresnel_spheres.json --vary objects.0.material=glass_reflection,water_reflection,gold,silver,copper,aluminium,chromium,gold_lecture_approx --width 150 --height 150 -o $out/fresnel_spheres.png
plot "Fresnel reflectance against angle" fresnel.svg "The lecture's Real-Time Rendering figure, drawn from shade's own functions: glass, water and the measured metals (Rec.709 luminance of the RGB reflectance), and gold with the lecture's approximation (dashed)." -- \
  "$shade" plot fresnel -o $out/fresnel.svg
plot "Spotlight falloff" spot_falloff.svg "spot_factor against the angle from the axis, cut-off 30 degrees, exponents 1, 5, 20, 100." -- \
  "$shade" plot spot --cutoff 30 --exponents 1,5,20,100 -o $out/spot_falloff.svg
entry "Refraction and total internal reflection" refraction.png "Snell's law through a glass sphere and a thick glass slab (ior 1.5, exact Fresnel); past the critical angle (41.8 degrees) the slab's inner faces reflect totally." -- \
  "$shade" render $g/refraction.json -o $out/refraction.png
if [ -f ../shared/assets/hdri/blender/city.hdr ]; then
  entry "Environment-map reflection" environment.png "The rasterizer's environment map: a chrome teapot looks up Blender's city.hdr in the mirror direction of each pixel (no secondary rays)." -- \
    "$shade" render $g/environment.json -o $out/environment.png
else
  echo "gallery: skipping environment.png (needs ../shared/assets/hdri)" >&2
fi
if [ -d ../shared/assets/meshes/cornell_box ]; then
  entry "Ambient light against indirect light" ambient_vs_indirect.png "The Cornell box under one spot light, the same direct light in both: the rasterizer adds the lecture's constant ambient term (0.25); the path tracer computes the light the walls pass to each other (the red and green bleed onto the white), and ignores the ambient term." -- \
    "$shade" grid $g/cornell_indirect.json --vary render.renderer=raster,path -o $out/ambient_vs_indirect.png
fi
if [ -d ../shared/assets/gltf ]; then
  entry "Real models: a textured glTF box" box_textured.png "Khronos' BoxTextured.glb given directly: its camera-less scene framed automatically, its base-colour texture (sRGB, mip-mapped) on the pbr material, ray traced." -- \
    "$shade" render ../shared/assets/gltf/BoxTextured-glTF-Binary/BoxTextured.glb --renderer trace --spp 4 --width 320 --height 240 -o $out/box_textured.png
  entry "Real models: the COLLADA duck" duck.png "The Khronos COLLADA duck through Assimp: its camera, its directional light, its Blinn material and TGA texture." -- \
    "$shade" render ../shared/assets/collada/duck.dae --spp 4 --width 320 --height 240 -o $out/duck.png
fi
entry "Tone mappers" tonemaps.png "The same HDR film through clamp, Reinhard, ACES (Narkowicz), AgX and Khronos PBR Neutral." -- \
  "$shade" grid $g/hdr_scene.json --vary render.tonemap=clamp,reinhard,aces,agx,neutral -o $out/tonemaps.png
entry "The lecture's and OpenGL's lighting equations" lighting.png "The default scene with the lecture's equation and with OpenGL 2.1's (per-light ambient inside attenuation and spot)." -- \
  "$shade" grid scenes/teapot.json --vary render.lighting=lecture,opengl --width 360 --height 270 -o $out/lighting.png
entry "The teapot with different parameters" teapot_grid.png "The lecture's closing table: shininess across, specular down." -- \
  "$shade" grid scenes/teapot.json --vary materials.porcelain.shininess=8,32,128 --vary materials.porcelain.specular=0.2,0.5,0.9 --width 240 --height 180 -o $out/teapot_grid.png

# Replace the README's gallery section.
python3 - "$section" <<'PY'
import sys, re
section = open(sys.argv[1]).read()
readme = open("README.md").read()
begin, end = "<!-- gallery:begin -->", "<!-- gallery:end -->"
new = begin + "\n<!-- generated by scripts/gallery.sh (make gallery); do not edit by hand -->\n\n" + section + end
readme = re.sub(re.escape(begin) + ".*?" + re.escape(end), lambda m: new, readme, flags=re.S)
open("README.md", "w").write(readme)
PY
echo "gallery: docs/gallery and README.md updated" >&2
