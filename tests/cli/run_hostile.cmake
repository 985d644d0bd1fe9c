# Hostile files through the command line (issue 12): this script writes each file into WORKDIR
# and runs `shade render FILE -o out.png` on it; each must exit 1 within seconds with exactly one
# line on stderr, `shade: error: FILE...`, and write no picture. The files are generated here,
# not committed.
file(REMOVE_RECURSE ${WORKDIR})
file(MAKE_DIRECTORY ${WORKDIR})
set(cases)
# glTF whose extras nest 100,000 deep (tinygltf's recursive parser overflows the stack).
string(REPEAT "[" 100000 open)
string(REPEAT "]" 100000 close)
file(WRITE ${WORKDIR}/deep.gltf "{\"asset\": {\"version\": \"2.0\", \"extras\": ${open}${close}}}")
list(APPEND cases deep.gltf)
# COLLADA nodes 10,000 deep, and a node that instances itself.
string(REPEAT "<node>" 10000 open)
string(REPEAT "</node>" 10000 close)
set(head "<?xml version=\"1.0\"?><COLLADA xmlns=\"http://www.collada.org/2005/11/COLLADASchema\" version=\"1.4.1\">")
set(tail "<scene><instance_visual_scene url=\"#s\"/></scene></COLLADA>")
file(WRITE ${WORKDIR}/deep.dae "${head}<library_visual_scenes><visual_scene id=\"s\">${open}${close}</visual_scene></library_visual_scenes>${tail}")
file(WRITE ${WORKDIR}/self.dae "${head}<library_visual_scenes><visual_scene id=\"s\"><node id=\"a\"><instance_node url=\"#a\"/></node></visual_scene></library_visual_scenes>${tail}")
list(APPEND cases deep.dae self.dae)
# A truncated ASCII PLY (Assimp 5.2 aborts), and one declaring 2^28 vertices over 8 bytes.
file(WRITE ${WORKDIR}/cut.ply "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1")
file(WRITE ${WORKDIR}/huge.ply "ply\nformat binary_little_endian 1.0\nelement vertex 268435456\nproperty float x\nend_header\n12345678")
list(APPEND cases cut.ply huge.ply)
# A FIFO and a directory given as the model.
execute_process(COMMAND mkfifo ${WORKDIR}/fifo.obj RESULT_VARIABLE made)
if(made EQUAL 0)
  list(APPEND cases fifo.obj)
endif()
file(MAKE_DIRECTORY ${WORKDIR}/folder.gltf)
list(APPEND cases folder.gltf)
# A scene whose environment is a truncated Radiance HDR (stb_image loops forever on it).
file(WRITE ${WORKDIR}/env.json "{\"camera\": {\"position\": [0, 0, 3], \"look_at\": [0, 0, 0]}, \"environment\": {\"file\": \"cut.hdr\"}, \"objects\": [{\"shape\": \"sphere\"}]}")
file(WRITE ${WORKDIR}/cut.hdr "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 512 +X 1024\nABCDEFG")
set(expect_env.json cut.hdr) # after the scene's own line that says which field loads it
list(APPEND cases env.json)

foreach(c ${cases})
  execute_process(COMMAND ${SHADE} render ${c} -o out.png WORKING_DIRECTORY ${WORKDIR}
                  RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 30)
  set(named ${c})
  set(want 1)
  set(start "^")
  if(DEFINED expect_${c})
    set(named ${expect_${c}})
    set(want 2)
    set(start "\n")
  endif()
  string(REGEX MATCHALL "\n" lines "${err}")
  list(LENGTH lines n)
  if(NOT code EQUAL 1 OR NOT n EQUAL want OR NOT err MATCHES "${start}shade: error: ${named}:")
    message(FATAL_ERROR "${c}: exit code ${code}, ${n} lines, expected 1 and ${want} line(s), the last naming ${named}:\n${err}")
  endif()
  if(EXISTS ${WORKDIR}/out.png)
    message(FATAL_ERROR "${c}: a picture was written")
  endif()
  message(STATUS "ok ${c}: ${err}")
endforeach()
