# CLI tests: each runs tests/cli/run_cli.cmake with the shade binary and checks exit code and
# message. Exit codes (docs/cli.md): 0 success, 1 bad input or failure, 2 bad usage.
set(SHADE_CLI_WORK ${CMAKE_CURRENT_BINARY_DIR}/cli-work)
file(MAKE_DIRECTORY ${SHADE_CLI_WORK})
set(D ${CMAKE_CURRENT_SOURCE_DIR}/data/cli)

function(shade_cli_test name code args)
  cmake_parse_arguments(T "" "REGEX;FORBID;FILE;NOFILE" "" ${ARGN})
  set(defs -DSHADE=$<TARGET_FILE:shade_cli> -DWORKDIR=${SHADE_CLI_WORK} -DEXPECT_CODE=${code} "-DARGS=${args}")
  if(T_REGEX)
    list(APPEND defs "-DEXPECT_REGEX=${T_REGEX}")
  endif()
  if(T_FORBID)
    list(APPEND defs "-DFORBID_REGEX=${T_FORBID}")
  endif()
  if(T_FILE)
    list(APPEND defs "-DEXPECT_FILE=${T_FILE}")
  endif()
  if(T_NOFILE)
    list(APPEND defs "-DFORBID_FILE=${T_NOFILE}")
  endif()
  add_test(NAME cli.${name} COMMAND ${CMAKE_COMMAND} ${defs} -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_cli.cmake)
  set_tests_properties(cli.${name} PROPERTIES LABELS cli)
endfunction()

shade_cli_test(help 0 "--help" REGEX "render.*info")
shade_cli_test(version 0 "--version" REGEX "shade ${PROJECT_VERSION}")
shade_cli_test(no_subcommand 2 "" REGEX "subcommand")
shade_cli_test(unknown_flag 2 "render ${D}/tiny.json --bogus" REGEX "bogus")
shade_cli_test(bad_spp 2 "render ${D}/tiny.json --spp 0" REGEX "spp")
shade_cli_test(bad_shading 2 "render ${D}/tiny.json --shading smooth" REGEX "smooth")
shade_cli_test(missing_scene 1 "render ${D}/no_such.json" REGEX "no_such.json: cannot open file")
shade_cli_test(syntax_error 1 "render ${D}/bad_syntax.json -o bad.png"
  REGEX "bad_syntax.json:2:25: trailing comma" NOFILE bad.png)
shade_cli_test(unknown_field 1 "render ${D}/unknown_field.json"
  REGEX "unknown_field.json:1:13: camera: unknown field 'postion' \\(did you mean 'position'\\?\\)")
shade_cli_test(bad_obj 1 "render ${D}/bad_obj_scene.json" REGEX "bad_nan.obj:2:3: expected a finite number, found 'nan'")
shade_cli_test(render_png 0 "render ${D}/tiny.json -o tiny.png --spp 4 --threads 2"
  REGEX "40x30, [0-9]+ triangles, 1 lights, phong shading, 4 spp, load [0-9.]+ s, render [0-9.]+ s, write [0-9.]+ s -> tiny.png" FILE tiny.png)
shade_cli_test(render_pfm 0 "render ${D}/tiny.json -o tiny.pfm --shading gouraud --lighting opengl -q" FILE tiny.pfm FORBID ".")
shade_cli_test(render_exr 0 "render ${D}/tiny.json -o tiny.exr --shading flat --width 20 --height 10" FILE tiny.exr)
shade_cli_test(render_flags 0 "render ${D}/tiny.json -o flags.png --exposure 1.5 --tonemap aces --cull back --two-sided off" FILE flags.png)
shade_cli_test(render_model 0 "render ${D}/../quad.obj -o quad.png" FILE quad.png)
shade_cli_test(bad_extension 2 "render ${D}/tiny.json -o tiny.bmp"
  REGEX "unknown output format '.bmp' \\(expected .png, .jpg, .jpeg, .exr, .hdr or .pfm\\)" NOFILE tiny.bmp)
shade_cli_test(missing_out_dir 1 "render ${D}/tiny.json -o nodir/x.png" REGEX "folder 'nodir' does not exist")
shade_cli_test(info 0 "info ${D}/tiny.json" REGEX "objects +1 \\(1 meshes\\), [0-9]+ triangles.*point +position \\(2, 3, 2\\)")
shade_cli_test(info_bad 1 "info ${D}/unknown_field.json" REGEX "did you mean 'position'")
shade_cli_test(render_trace 0 "render ${D}/tiny.json -o trace.png --renderer trace --max-depth 2 --spp 2 --light-samples 4 --seed 1"
  REGEX "ray tracer, depth 2, [0-9.e+]+ rays" FILE trace.png)
shade_cli_test(bad_renderer 2 "render ${D}/tiny.json --renderer photon" REGEX "photon")
shade_cli_test(bad_depth 2 "render ${D}/tiny.json --max-depth 1025" REGEX "max-depth")
# The path tracer: structure (exit codes, messages, files), not pixel values.
shade_cli_test(render_path 0 "render ${D}/tiny.json -o path.png --renderer path --spp 4"
  REGEX "path tracer, depth 16, 4 spp, [0-9.e+]+ rays" FILE path.png)
shade_cli_test(render_path_flags 0 "render ${D}/tiny.json -o path_flags.exr --renderer path --spp 2 --max-depth 3 --path-sampling light --no-russian-roulette --aperture 0.05 --focus-distance 4 --seed 3"
  REGEX "path tracer, depth 3, 2 spp" FILE path_flags.exr)
shade_cli_test(render_path_time 0 "render ${D}/tiny.json -o path_time.png --renderer path --time 0.5 --spp 1000000"
  REGEX "path tracer, depth 16, [0-9]+ spp" FILE path_time.png)
shade_cli_test(path_spp_limit_raster 2 "render ${D}/tiny.json -o spp300.png --spp 300" REGEX "--spp: 300 .*at most 256" NOFILE spp300.png)
shade_cli_test(path_spp_limit_file 1 "render ${D}/tiny.json -o spp300f.png --set render.spp=300 --renderer trace"
  REGEX "render.spp: 300 .*at most 256" NOFILE spp300f.png)
shade_cli_test(path_spp_from_file 0 "render ${D}/tiny.json -o spp300p.png --set render.spp=300 --set render.renderer=path -q" FILE spp300p.png)
shade_cli_test(path_bad_sampling 2 "render ${D}/tiny.json --renderer path --path-sampling bogus" REGEX "bogus")
shade_cli_test(path_bad_time 2 "render ${D}/tiny.json --renderer path --time -1" REGEX "--time")
shade_cli_test(path_ortho_aperture 2 "render ${D}/tiny.json --set camera.type=orthographic --aperture 0.1"
  REGEX "--aperture: only a perspective camera")
shade_cli_test(path_variance_png 0 "render ${D}/tiny.json -o var.png --renderer path --spp 4 --aov variance,normal"
  REGEX "variance -> var.variance.png" FILE var.variance.png)
shade_cli_test(path_variance_exr 0 "render ${D}/tiny.json -o var.exr --renderer path --spp 4 --aov variance" REGEX "debug views -> var.exr" FILE var.exr)
shade_cli_test(path_variance_needs_path 2 "render ${D}/tiny.json -o var2.png --aov variance" REGEX "--renderer path" NOFILE var2.variance.png)
shade_cli_test(path_grid 0 "grid ${D}/tiny.json --vary render.max_depth=1,4 --renderer path --spp 2 -o path_grid.png -q" FILE path_grid.png)
shade_cli_test(path_model 0 "render ${D}/../quad.obj -o path_quad.png --renderer path --spp 2" REGEX "path tracer" FILE path_quad.png)
# Ctrl-C: the first stops after the passes done and writes the picture (a shell script: it
# needs a background process and a signal).
add_test(NAME cli.path_sigint COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli/sigint.sh $<TARGET_FILE:shade_cli> ${SHADE_CLI_WORK} ${D}/tiny.json)
set_tests_properties(cli.path_sigint PROPERTIES LABELS cli SKIP_RETURN_CODE 77 TIMEOUT 120)
# Under MPI (docs/distributed.md): 1, 2 and 3 ranks give the single process's bytes; failures.
if(SHADE_MPI)
  add_test(NAME mpi.identical_and_failures COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli/mpi.sh ${MPIEXEC_EXECUTABLE}
           $<TARGET_FILE:shade_cli> ${SHADE_CLI_WORK} ${D}/tiny.json ${D}/bad_syntax.json)
  set_tests_properties(mpi.identical_and_failures PROPERTIES LABELS mpi TIMEOUT 600
                       ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
endif()
shade_cli_test(render_set 0 "render ${D}/tiny.json -o set.png --set materials.m.shininess=64 --set image.width=25 -q" FILE set.png)
shade_cli_test(render_set_bad 1 "render ${D}/tiny.json --set lights.9.intensity=2" REGEX "lights.9.intensity=2: '9' is not an index")
shade_cli_test(render_formats_jpg 0 "render ${D}/tiny.json -o tiny.jpg --tonemap agx --dither off" FILE tiny.jpg)
shade_cli_test(render_formats_hdr 0 "render ${D}/tiny.json -o tiny.hdr --tonemap neutral" FILE tiny.hdr)
shade_cli_test(render_png16_alpha 0 "render ${D}/tiny.json -o tiny16.png --bit-depth 16 --alpha --tonemap reinhard --white 2" FILE tiny16.png)
shade_cli_test(render_aov 0 "render ${D}/tiny.json -o aov.png --aov normal,ndotl,fresnel,depth"
  REGEX "normal -> aov.normal.png.*ndotl.light0 -> aov.ndotl.light0.png" FILE aov.depth.png)
shade_cli_test(render_aov_exr 0 "render ${D}/tiny.json -o aov.exr --aov all --renderer trace" REGEX "debug views -> aov.exr" FILE aov.exr)
shade_cli_test(render_aov_bad 2 "render ${D}/tiny.json --aov bogus" REGEX "bogus")
shade_cli_test(grid 0 "grid ${D}/tiny.json --vary materials.m.shininess=4,64 --vary render.shading=flat,phong -o sheet.png --width 40 --height 30 -q" FILE sheet.png)
shade_cli_test(grid_bad_path 1 "grid ${D}/tiny.json --vary materials.m.shininess.x=4,64 -o sheet2.png -q" REGEX "not an object" NOFILE sheet2.png)
shade_cli_test(grid_bad_format 2 "grid ${D}/tiny.json --vary render.spp=1,4 -o sheet.exr"
  REGEX "sheet.exr: unknown output format '.exr' \\(expected .png, .jpg or .jpeg\\)")
shade_cli_test(plot_fresnel 0 "plot fresnel -o fresnel.svg" FILE fresnel.svg)
shade_cli_test(plot_spot 0 "plot spot --cutoff 25 --exponents 1,10 -o spot.svg" FILE spot.svg)
shade_cli_test(compare_same 0 "compare ${D}/ref_a.pfm ${D}/ref_a.pfm --threshold 0" REGEX "RMSE +0\n.*SSIM +1")
shade_cli_test(compare_differ 3 "compare ${D}/ref_a.pfm ${D}/ref_b.pfm --threshold 0.01 --diff diff.png" REGEX "linear values.*FAILED" FILE diff.png)
shade_cli_test(compare_psnr 0 "compare ${D}/ref_a.pfm ${D}/ref_b.pfm --metric psnr --threshold 5" REGEX "passed")
shade_cli_test(compare_size 1 "compare ${D}/ref_a.pfm ${D}/ref_c.pfm" REGEX "differ in size")
shade_cli_test(compare_missing 1 "compare ${D}/ref_a.pfm ${D}/nope.png" REGEX "nope.png: cannot open file")
shade_cli_test(model_escape 0 "render ${D}/../models/escape/escape.obj -o esc.png" REGEX "warning: .*outside the model's folder \\(pass --allow-outside-paths.*default material" FILE esc.png)
shade_cli_test(model_escape_buffer 1 "render ${D}/../models/escape/escape.gltf -o esc3.png" REGEX "outside the model's folder \\(pass --allow-outside-paths" NOFILE esc3.png)
shade_cli_test(model_escape_allowed 0 "render ${D}/../models/escape/escape.obj -o esc2.png --allow-outside-paths -q" FILE esc2.png)
shade_cli_test(model_gltf 0 "render ${D}/../models/strip.gltf -o strip.png --renderer trace -q" FILE strip.png)
shade_cli_test(model_force 0 "info ${D}/../models/strip.gltf" REGEX "gold-ish +pbr, base \\(1, 0.5, 0\\), metallic 1, roughness 0.5")
shade_cli_test(model_force_render 0 "render ${D}/../models/strip.gltf -o forced.png --model blinn-phong -q" FILE forced.png)
shade_cli_test(model_textured 0 "render ${D}/../models/textured/quad.obj -o textured.png --spp 4" REGEX "quad.obj: 800x600, 2 triangles" FILE textured.png FORBID "warning")
shade_cli_test(model_textured_trace 0 "render ${D}/../models/textured/quad.obj -o textured_t.png --renderer trace -q" FILE textured_t.png)
# shade bench (docs/performance.md#shade-bench): the JSON fields and the frames that ran.
foreach(r raster trace path)
  add_test(NAME cli.bench_json_${r} COMMAND ${CMAKE_COMMAND} -DSHADE=$<TARGET_FILE:shade_cli> -DWORKDIR=${SHADE_CLI_WORK}
           -DSCENE=${D}/tiny.json -DFRAMES=5 -DRENDERER=${r} -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/bench.cmake)
  set_tests_properties(cli.bench_json_${r} PROPERTIES LABELS cli)
endforeach()
shade_cli_test(bench_table 0 "bench ${D}/tiny.json --frames 3 --warmup 0 --threads 1"
  REGEX "load +[0-9.]+ s.*frames +3 timed after 0 warm-up.*frame +median [0-9.]+ ms, min [0-9.]+ ms.*triangles/s.*peak RSS +[0-9.]+ MB")
shade_cli_test(bench_bad_frames 2 "bench ${D}/tiny.json --frames 0" REGEX "frames")
# Usage errors (issue 12, group 2): one line `shade: error: ...` (CLI11's own messages included),
# the closest flag or subcommand suggested, values quoted as given, NaN and infinities refused.
shade_cli_test(usage_one_line 2 "render ${D}/tiny.json --bogus"
  REGEX "^shade: error: render: unknown flag '--bogus' \\(see shade render --help\\)\n$" FORBID "Run with")
shade_cli_test(usage_flag_suggestion 2 "render ${D}/tiny.json --sp 3" REGEX "unknown flag '--sp' \\(did you mean '--spp'\\?\\)")
shade_cli_test(usage_subcommand_suggestion 2 "rendr ${D}/tiny.json"
  REGEX "^shade: error: unknown subcommand 'rendr' \\(did you mean 'render'\\?\\)")
shade_cli_test(usage_missing_scene 2 "render" REGEX "^shade: error: render: scene is required\n$")
shade_cli_test(usage_not_a_number 2 "render ${D}/tiny.json --spp abc" REGEX "^shade: error: render: --spp: 'abc' is not a number\n$")
shade_cli_test(usage_not_whole 2 "render ${D}/tiny.json --width 2.5" REGEX "--width: '2.5' is not a whole number")
shade_cli_test(usage_exact_value 2 "render ${D}/tiny.json --exposure 64.0000001"
  REGEX "--exposure: '64.0000001' is out of range: expected -64..64")
shade_cli_test(usage_overflow 2 "render ${D}/tiny.json --exposure 1e400" REGEX "--exposure: '1e400' is out of range")
shade_cli_test(usage_choice_suggestion 2 "render ${D}/tiny.json --renderer trac"
  REGEX "--renderer: 'trac' is not one of raster, trace, path \\(did you mean 'trace'\\?\\)")
foreach(flag exposure white aperture focus-distance time)
  shade_cli_test(usage_nan_${flag} 2 "render ${D}/tiny.json -o nan_${flag}.png --${flag} nan"
    REGEX "--${flag}: 'nan' is not a finite number" NOFILE nan_${flag}.png)
  shade_cli_test(usage_inf_${flag} 2 "render ${D}/tiny.json -o inf_${flag}.png --${flag} inf"
    REGEX "--${flag}: 'inf' is not a finite number" NOFILE inf_${flag}.png)
endforeach()
shade_cli_test(usage_nan_compare_exposure 2 "compare ${D}/ref_a.pfm ${D}/ref_b.pfm --exposure nan" REGEX "'nan' is not a finite number")
shade_cli_test(usage_nan_threshold 2 "compare ${D}/ref_a.pfm ${D}/ref_b.pfm --threshold nan" REGEX "--threshold: 'nan' is not a finite number")
shade_cli_test(usage_nan_cutoff 2 "plot spot --cutoff nan -o nan.svg" REGEX "--cutoff: 'nan' is not a finite number" NOFILE nan.svg)
shade_cli_test(usage_nan_exponent 2 "plot spot --exponents 1,nan -o nan2.svg" REGEX "--exponents: 'nan' is not a finite number" NOFILE nan2.svg)
# --set before the scene argument (one value per --set).
shade_cli_test(set_before_scene 0 "render --set image.width=20 ${D}/tiny.json -o set_before.png" REGEX "20x30" FILE set_before.png)
shade_cli_test(set_before_scene_info 0 "info --set lights.0.position=[1,1,1] ${D}/tiny.json" REGEX "point +position \\(1, 1, 1\\)")
# Outputs (issue 12, groups 2 and 3): checked before rendering, one atomic writer (outputs.sh:
# FIFO and folder outputs, debug views all or nothing, SIGTERM, NaN never passes compare).
add_test(NAME cli.outputs COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli/outputs.sh $<TARGET_FILE:shade_cli> ${SHADE_CLI_WORK} ${D}/tiny.json)
set_tests_properties(cli.outputs PROPERTIES LABELS cli TIMEOUT 120)
shade_cli_test(output_checked_first 1 "render ${D}/bad_syntax.json -o nodir/x.png" REGEX "folder 'nodir' does not exist" FORBID "trailing comma")
shade_cli_test(compare_diff_over_input 1 "compare ${D}/ref_a.pfm ${D}/ref_b.pfm --diff ${D}/ref_b.pfm"
  REGEX "ref_b.pfm: cannot write: it is the input file")
shade_cli_test(plot_bad_extension 2 "plot fresnel -o fresnel.png" REGEX "unknown output format '.png' \\(expected .svg\\)" NOFILE fresnel.png)
# --width or --height alone keeps the scene's aspect ratio (tiny.json: 40x30).
shade_cli_test(width_alone 0 "render ${D}/tiny.json -o wide.png --width 80" REGEX "80x60," FILE wide.png)
shade_cli_test(height_alone 0 "render ${D}/tiny.json -o tall.png --height 15" REGEX "20x15," FILE tall.png)
shade_cli_test(width_alone_too_tall 2 "render ${D}/tiny.json -o too_tall.png --set image.height=300 --width 16384"
  REGEX "--width: 16384 keeps the scene's aspect ratio only with a height of 122880, more than 16384" NOFILE too_tall.png)
# Flags the output format ignores say so.
shade_cli_test(ignored_alpha 0 "render ${D}/tiny.json -o ign.jpg --alpha" REGEX "warning: --alpha is ignored for .jpg" FILE ign.jpg)
shade_cli_test(ignored_bits 0 "render ${D}/tiny.json -o ign.hdr --bit-depth 16" REGEX "warning: --bit-depth 16 is ignored for .hdr" FILE ign.hdr)
shade_cli_test(ignored_none 0 "render ${D}/tiny.json -o ign.png --alpha --bit-depth 16" FORBID "warning" FILE ign.png)
# Huge requests refused before allocation, with the size they would need.
shade_cli_test(huge_frame 1 "render ${D}/tiny.json -o huge.png --width 16384 --height 16384 --spp 256"
  REGEX "16384x16384 at 256 spp is 68719476736 samples in one frame \\(buffers: about [0-9.]+ GB\\)" NOFILE huge.png)
shade_cli_test(huge_sheet 1 "grid ${D}/tiny.json --vary render.spp=1,2 -o huge_sheet.png --width 16384 --height 100 -q"
  REGEX "2 cells of 16384x100 make a 32792x[0-9]+ contact sheet, more than 16384" NOFILE huge_sheet.png)
# shade info: light colours, emission and textures; names from files printed without their
# control bytes (the escape sequences in control_name.json would retitle and clear a terminal).
string(ASCII 27 SHADE_ESC)
string(ASCII 7 SHADE_BEL)
shade_cli_test(info_control_bytes 0 "info ${D}/control_name.json"
  REGEX "evil\\\\x1b\\]0;pwned\\\\x07\\\\x1b\\[2J blinn-phong.*emission \\(0.1, 0, 0\\)" FORBID "${SHADE_ESC}|${SHADE_BEL}")
shade_cli_test(info_light_colour 0 "info ${D}/control_name.json" REGEX "point .*colour diffuse \\(0.5, 0.25, 1\\)")
shade_cli_test(info_textures 0 "info ${D}/../models/textured/quad.obj" REGEX "textures: colour [0-9]+x[0-9]+")
shade_cli_test(info_outside_paths 0 "info ${D}/../models/escape/escape.obj --allow-outside-paths" REGEX "triangles")
# Without the flag the outside material library is not read: a problem line, not a failure (issue 12).
shade_cli_test(info_outside_refused 0 "info ${D}/../models/escape/escape.obj" REGEX "problems +2.*outside the model.s folder \\(pass --allow-outside-paths")
# --set: a field of a material that does not exist, a number out of range, a bad value: each
# error names the argument.
shade_cli_test(set_no_material 1 "render ${D}/tiny.json -o set_nm.png --set materials.n.shininess=3"
  REGEX "--set materials.n.shininess=3: the scene has no material 'n' \\(did you mean 'm'\\?\\)" NOFILE set_nm.png)
shade_cli_test(set_out_of_range 1 "render ${D}/tiny.json -o set_oor.png --set materials.m.shininess=1e400"
  REGEX "--set materials.m.shininess=1e400: .*out of range" NOFILE set_oor.png)
shade_cli_test(set_bad_value 1 "render ${D}/tiny.json -o set_bv.png --set materials.m.shininess=shiny"
  REGEX "^shade: error: --set materials.m.shininess=shiny: materials.m.shininess: expected a number" NOFILE set_bv.png)
shade_cli_test(set_new_material 0 "info ${D}/tiny.json --set materials.n={}" REGEX "materials +2")
# `make demo` builds the shade CLI only (issue 12, group 4); `make test` builds everything.
add_test(NAME cli.make_demo_one_target
         COMMAND sh -c "make -n -C '${PROJECT_SOURCE_DIR}' demo | grep -q -- '--target shade_cli' && ! make -n -C '${PROJECT_SOURCE_DIR}' demo | grep -E 'cmake --build [^|]*$' | grep -v -q -- '--target' && make -n -C '${PROJECT_SOURCE_DIR}' test | grep -E 'cmake --build' | grep -v -q -- '--target'")
set_tests_properties(cli.make_demo_one_target PROPERTIES LABELS cli)
# A picture that is black for a reason says so (docs/cli.md#warnings): nothing lights the scene, or
# emission in a renderer that does not light with it; the picture is still written.
shade_cli_test(warn_unlit 0 "render ${D}/unlit.json -o unlit.png -q" REGEX "shade: warning: nothing lights the scene \\(no lights, ambient or environment\\).*add a light" FILE unlit.png)
shade_cli_test(warn_unlit_path 0 "render ${D}/unlit.json -o unlit_path.png -q --renderer path --spp 1" REGEX "warning: nothing lights the scene \\(no lights, emissive materials or environment\\)")
shade_cli_test(warn_glow_raster 0 "render ${D}/glow.json -o glow.png -q" REGEX "warning: emissive material 'lamp' glows but lights nothing else in the rasterizer, and nothing else lights the scene; --renderer path lights with emission")
shade_cli_test(warn_glow_path 0 "render ${D}/glow.json -o glow_path.png -q --renderer path --spp 1" FORBID "warning")
shade_cli_test(warn_lit 0 "render ${D}/tiny.json -o lit.png -q" FORBID "warning")
shade_cli_test(model_ground 0 "render ${D}/../models/tri.stl -o ground.png --ground --renderer trace -q --width 40 --height 30" FILE ground.png FORBID ".")
# --fov and --env work for model files as for scene files: a narrower field of view and an
# environment behind the model each change the picture (compare exits 3 at threshold 0).
add_test(NAME cli.model_fov_env COMMAND sh -c "cd '${SHADE_CLI_WORK}' && S='$<TARGET_FILE:shade_cli>' && \
\"$S\" render '${D}/../quad.obj' -o fov_a.pfm --width 80 -q && \"$S\" render '${D}/../quad.obj' -o fov_b.pfm --width 80 --fov 15 -q && \
{ \"$S\" compare fov_a.pfm fov_b.pfm --threshold 0 >/dev/null; test $? -eq 3; } && \
\"$S\" render '${D}/tiny.json' -o env_src.exr -q && \"$S\" render '${D}/../quad.obj' -o env_b.pfm --width 80 --env env_src.exr --renderer trace -q && \
\"$S\" render '${D}/../quad.obj' -o env_a.pfm --width 80 --renderer trace -q && \
{ \"$S\" compare env_a.pfm env_b.pfm --threshold 0 >/dev/null; test $? -eq 3; }")
set_tests_properties(cli.model_fov_env PROPERTIES LABELS cli)
shade_cli_test(fov_nan 2 "render ${D}/../quad.obj --fov nan" REGEX "--fov: 'nan' is not a finite number")
shade_cli_test(fov_ortho 2 "render ${D}/tiny.json --set camera.type=orthographic --fov 30" REGEX "--fov: only a perspective camera")
shade_cli_test(env_missing 1 "render ${D}/../quad.obj --env nope.hdr -o env_missing.png" REGEX "nope.hdr: cannot open file" NOFILE env_missing.png)

# Hostile files (generated by the script, not committed): exit 1, one line naming the file.
add_test(NAME cli.hostile_files
  COMMAND ${CMAKE_COMMAND} -DSHADE=$<TARGET_FILE:shade_cli> -DWORKDIR=${CMAKE_CURRENT_BINARY_DIR}/cli-hostile
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_hostile.cmake)
set_tests_properties(cli.hostile_files PROPERTIES LABELS cli TIMEOUT 120)

# --up z turns a Z-up model (Blender's OBJ export) to +y up before framing: it renders as the same
# wedge turned by hand, (x, y, z) -> (x, z, -y), does (to float rounding of the rotation), and
# unlike the Z-up file rendered without the flag. --up on a scene file is refused.
add_test(NAME cli.model_up_z COMMAND sh -c "cd '${SHADE_CLI_WORK}' && S='$<TARGET_FILE:shade_cli>' && M='${D}/../models/zup' && \
\"$S\" render \"$M/wedge_zup.obj\" --up z -o up_z.pfm --width 80 -q && \"$S\" render \"$M/wedge_yup.obj\" -o up_y.pfm --width 80 -q && \
\"$S\" render \"$M/wedge_zup.obj\" -o up_none.pfm --width 80 -q && \
\"$S\" compare up_z.pfm up_y.pfm --threshold 1e-6 >/dev/null && \
{ \"$S\" compare up_none.pfm up_y.pfm --threshold 1e-3 >/dev/null; test $? -eq 3; }")
set_tests_properties(cli.model_up_z PROPERTIES LABELS cli)
shade_cli_test(model_up_bad 2 "render ${D}/../models/zup/wedge_zup.obj --up x -o up_bad.png" REGEX "--up: 'x' is not one of y, z" NOFILE up_bad.png)
shade_cli_test(model_up_scene 2 "render ${D}/tiny.json --up z -o up_scene.png" REGEX "--up: applies to a model file given directly" NOFILE up_scene.png)
# --camera picks a glTF's camera: file (the default) is its first, N its N-th (as the same file
# holding only that camera), auto the framing of the file without cameras; the two cameras differ.
add_test(NAME cli.model_camera COMMAND sh -c "cd '${SHADE_CLI_WORK}' && S='$<TARGET_FILE:shade_cli>' && M='${D}/../models/cameras' && \
\"$S\" render \"$M/two_cameras.gltf\" -o cam_default.pfm --width 80 -q && \"$S\" render \"$M/two_cameras.gltf\" --camera 1 -o cam_1.pfm --width 80 -q && \
\"$S\" render \"$M/two_cameras.gltf\" --camera 2 -o cam_2.pfm --width 80 -q && \"$S\" render \"$M/second_camera.gltf\" -o cam_only2.pfm --width 80 -q && \
\"$S\" render \"$M/two_cameras.gltf\" --camera auto -o cam_auto.pfm --width 80 -q && \"$S\" render \"$M/no_camera.gltf\" -o cam_none.pfm --width 80 -q && \
\"$S\" compare cam_default.pfm cam_1.pfm --threshold 0 >/dev/null && \"$S\" compare cam_2.pfm cam_only2.pfm --threshold 0 >/dev/null && \
\"$S\" compare cam_auto.pfm cam_none.pfm --threshold 0 >/dev/null && \
{ \"$S\" compare cam_1.pfm cam_2.pfm --threshold 1e-3 >/dev/null; test $? -eq 3; }")
set_tests_properties(cli.model_camera PROPERTIES LABELS cli)
shade_cli_test(model_camera_missing 1 "render ${D}/../models/cameras/two_cameras.gltf --camera 3 -o cam3.png" REGEX "shade: error: [^ ]*two_cameras.gltf: --camera 3: the model has 2 cameras \\(expected 1..2, file or auto\\)" NOFILE cam3.png)
shade_cli_test(model_camera_none 1 "render ${D}/../models/cameras/no_camera.gltf --camera 1 -o cam_n.png" REGEX "the model has no cameras" NOFILE cam_n.png)
shade_cli_test(model_camera_bad 2 "render ${D}/../models/cameras/two_cameras.gltf --camera 0 -o cam0.png" REGEX "--camera: '0' is not file, auto or a camera number" NOFILE cam0.png)
shade_cli_test(model_camera_scene 2 "render ${D}/tiny.json --camera auto -o cam_scene.png" REGEX "--camera: applies to a model file given directly" NOFILE cam_scene.png)
# --set on a model file given directly edits the scene file shade makes of it (docs/cli.md): a
# no-op override gives the picture of the direct path (a floor under it: to float rounding), and
# --set camera.fov / render.shading give the pictures of --fov / --shading, which change the
# loaded scene instead; grid --vary works on a model file too.
add_test(NAME cli.model_set COMMAND sh -c "cd '${SHADE_CLI_WORK}' && S='$<TARGET_FILE:shade_cli>' && Q='${D}/../quad.obj' && G='${D}/../models/tri.stl' && \
\"$S\" render \"$Q\" -o set_none.pfm --width 80 -q && \"$S\" render \"$Q\" --set ambient=[0.05,0.05,0.05] -o set_noop.pfm --width 80 -q && \
\"$S\" compare set_none.pfm set_noop.pfm --threshold 0 >/dev/null && \
\"$S\" render \"$G\" --ground --renderer trace -o set_g0.pfm --width 80 -q && \"$S\" render \"$G\" --ground --renderer trace --set description=x -o set_g1.pfm --width 80 -q && \
\"$S\" compare set_g0.pfm set_g1.pfm --threshold 1e-6 >/dev/null && \
\"$S\" render \"$Q\" --set camera.fov=15 --set render.shading=flat -o set_fov.pfm --width 80 -q && \"$S\" render \"$Q\" --fov 15 --shading flat -o flag_fov.pfm --width 80 -q && \
\"$S\" compare set_fov.pfm flag_fov.pfm --threshold 0 >/dev/null && \
{ \"$S\" compare set_fov.pfm set_none.pfm --threshold 1e-3 >/dev/null; test $? -eq 3; } && \
\"$S\" render \"$Q\" --set lights.0.diffuse=[0,0,0] -o set_dark.pfm --width 80 -q && \
{ \"$S\" compare set_dark.pfm set_none.pfm --threshold 1e-3 >/dev/null; test $? -eq 3; }")
set_tests_properties(cli.model_set PROPERTIES LABELS cli)
shade_cli_test(model_set_light_index 1 "render ${D}/../quad.obj --set lights.7.diffuse=1 -o set_bad.png" REGEX "shade: error: [^ ]*quad.obj: --set lights.7.diffuse=1: '7' is not an index of the array \\(it has 3 items\\)" NOFILE set_bad.png)
shade_cli_test(model_set_range 1 "info ${D}/../quad.obj --set camera.fov=1e400" REGEX "camera.fov=1e400: number out of range")
shade_cli_test(model_grid_vary 0 "grid ${D}/../quad.obj --vary camera.fov=20,40 --width 40 --height 30 -o model_grid.png -q" FILE model_grid.png)

# --math and render.math (docs/theory.md#fast-math): both values render, others are refused.
shade_cli_test(math_exact 0 "render ${D}/tiny.json -o math_exact.png --math exact -q" FILE math_exact.png FORBID ".")
shade_cli_test(math_fast_from_file 0 "render ${D}/tiny.json -o math_fast.png --set render.math=fast -q" FILE math_fast.png)
shade_cli_test(bad_math 2 "render ${D}/tiny.json --math quick" REGEX "--math.*quick")
shade_cli_test(bad_math_field 1 "render ${D}/tiny.json --set render.math=quick -o bad_math.png"
  REGEX "render.math" NOFILE bad_math.png)
