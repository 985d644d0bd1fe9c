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
  REGEX "40x30, [0-9]+ triangles, 1 lights, phong shading, 4 spp, [0-9.]+ s -> tiny.png" FILE tiny.png)
shade_cli_test(render_pfm 0 "render ${D}/tiny.json -o tiny.pfm --shading gouraud --lighting opengl -q" FILE tiny.pfm FORBID ".")
shade_cli_test(render_exr 0 "render ${D}/tiny.json -o tiny.exr --shading flat --width 20 --height 10" FILE tiny.exr)
shade_cli_test(render_flags 0 "render ${D}/tiny.json -o flags.png --exposure 1.5 --tonemap aces --cull back --two-sided off" FILE flags.png)
shade_cli_test(render_model 0 "render ${D}/../quad.obj -o quad.png" FILE quad.png)
shade_cli_test(bad_extension 2 "render ${D}/tiny.json -o tiny.bmp" REGEX "unknown output format '.bmp'" NOFILE tiny.bmp)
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
shade_cli_test(grid_bad_format 2 "grid ${D}/tiny.json --vary render.spp=1,4 -o sheet.exr" REGEX "contact sheet")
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

# Hostile files (generated by the script, not committed): exit 1, one line naming the file.
add_test(NAME cli.hostile_files
  COMMAND ${CMAKE_COMMAND} -DSHADE=$<TARGET_FILE:shade_cli> -DWORKDIR=${CMAKE_CURRENT_BINARY_DIR}/cli-hostile
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_hostile.cmake)
set_tests_properties(cli.hostile_files PROPERTIES LABELS cli TIMEOUT 120)
