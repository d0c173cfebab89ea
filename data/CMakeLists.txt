# The paper's data and the default configs are compiled into calbench_data, so the program carries
# its embedded default and `calbench reproduce` works from any folder.
file(GLOB_RECURSE data_files CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     ${CMAKE_CURRENT_SOURCE_DIR}/*.csv ${CMAKE_CURRENT_SOURCE_DIR}/*.toml ${CMAKE_CURRENT_SOURCE_DIR}/*.stl)
list(TRANSFORM data_files PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/ OUTPUT_VARIABLE data_paths)
string(JOIN "|" data_list ${data_files})
set(generated ${CMAKE_CURRENT_BINARY_DIR}/embedded_files.cpp)
add_custom_command(
  OUTPUT ${generated}
  COMMAND ${CMAKE_COMMAND} -DOUT=${generated} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}
          "-DFILES=${data_list}" -P ${PROJECT_SOURCE_DIR}/cmake/EmbedFiles.cmake
  DEPENDS ${data_paths} ${PROJECT_SOURCE_DIR}/cmake/EmbedFiles.cmake
  COMMENT "Embedding data/ into calbench_data"
  VERBATIM)
add_library(calbench_data STATIC embedded.cpp ${generated})
target_include_directories(calbench_data PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(calbench_data PRIVATE CALBENCH_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
calbench_warnings(calbench_data)
