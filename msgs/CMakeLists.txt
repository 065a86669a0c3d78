# Message schemas (FlatBuffers IDL) -> generated C++ in the build tree, plus the fires_msgs
# library: type traits, structural schema hashes, verification and JSON printing by reflection.
set(FIRES_SCHEMA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/schemas)
set(families common envelope camera stereo points pen curve mesh control truth demo)
set(gen_dir ${CMAKE_BINARY_DIR}/generated/fires/msgs)
file(MAKE_DIRECTORY ${gen_dir})

set(schemas "")
set(headers "")
foreach(f ${families})
  list(APPEND schemas ${FIRES_SCHEMA_DIR}/${f}.fbs)
  list(APPEND headers ${gen_dir}/${f}_generated.h)
endforeach()

add_custom_command(
  OUTPUT ${headers}
  COMMAND flatbuffers::flatc --cpp --gen-name-strings --scoped-enums --gen-object-api --gen-compare
          --cpp-std c++17 -o ${gen_dir} -I ${FIRES_SCHEMA_DIR} ${schemas}
  DEPENDS ${schemas} flatbuffers::flatc
  COMMENT "flatc: generating C++ for the message families"
  VERBATIM)

add_custom_command(
  OUTPUT ${gen_dir}/all.bfbs
  COMMAND flatbuffers::flatc -b --schema -o ${gen_dir} -I ${FIRES_SCHEMA_DIR} ${FIRES_SCHEMA_DIR}/all.fbs
  DEPENDS ${schemas} ${FIRES_SCHEMA_DIR}/all.fbs flatbuffers::flatc
  COMMENT "flatc: binary reflection schema"
  VERBATIM)

string(REPLACE ";" "," families_csv "${families}")
add_custom_command(
  OUTPUT ${gen_dir}/embedded_schema.cpp
  COMMAND ${CMAKE_COMMAND} -DBFBS=${gen_dir}/all.bfbs -DSCHEMA_DIR=${FIRES_SCHEMA_DIR}
          -DFAMILIES=${families_csv} -DOUT=${gen_dir}/embedded_schema.cpp
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_schema.cmake
  DEPENDS ${gen_dir}/all.bfbs ${schemas} ${CMAKE_CURRENT_SOURCE_DIR}/embed_schema.cmake
  COMMENT "embedding the message schemas"
  VERBATIM)

add_custom_target(fires_msgs_generated DEPENDS ${headers})

add_library(fires_msgs
  src/schema.cpp
  src/json.cpp
  src/instants.cpp
  ${gen_dir}/embedded_schema.cpp
  ${headers})
add_dependencies(fires_msgs fires_msgs_generated)
target_include_directories(fires_msgs PUBLIC include ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(fires_msgs PUBLIC flatbuffers::flatbuffers_shared)
add_subdirectory(mesh_codec)

fires_doctest(test_msgs_codec SOURCES tests/test_codec.cpp LIBS fires_msgs)
fires_doctest(test_msgs_instants SOURCES tests/test_instants.cpp LIBS fires_msgs)
