# robomill_add_model(TARGET MODEL.toml): generates the equations of motion of a model file with
# robomill-gen at build time (again whenever the file changes) and compiles them into TARGET, which
# then links robomill::runtime. The model's `name` (say arm) gives
#   #include "robomill_models/arm.h"      // declares robomill_model_arm()
#   robomill::Model model = robomill::make_model(*robomill_model_arm());
# Generated files go to ${CMAKE_CURRENT_BINARY_DIR}/robomill_models/.
function(robomill_add_model target model_file)
  if(NOT TARGET ${target})
    message(FATAL_ERROR "robomill_add_model: no target '${target}'")
  endif()
  get_filename_component(model_file "${model_file}" ABSOLUTE BASE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
  if(NOT EXISTS "${model_file}")
    message(FATAL_ERROR "robomill_add_model: ${model_file}: no such model file")
  endif()
  # The generated file is named after the model's `name` key (the first one, at the top level).
  file(STRINGS "${model_file}" name_lines REGEX "^[ \t]*name[ \t]*=")
  list(GET name_lines 0 name_line)
  if(NOT name_line MATCHES "^[ \t]*name[ \t]*=[ \t]*\"([A-Za-z_][A-Za-z0-9_]*)\"")
    message(FATAL_ERROR "robomill_add_model: ${model_file}: no top-level `name = \"...\"` (a C identifier)")
  endif()
  set(name ${CMAKE_MATCH_1})
  if(name IN_LIST ROBOMILL_SHIPPED_MODELS)
    string(REPLACE ";" ", " shipped "${ROBOMILL_SHIPPED_MODELS}")
    message(FATAL_ERROR "robomill_add_model: ${model_file}: '${name}' is the name of a model shipped in "
                        "robomill::runtime (${shipped}); give the model another name")
  endif()
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${model_file}")
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/robomill_models)
  # Two translation units (the parts of long functions spread over both), compiled in parallel.
  set(source ${dir}/${name}.cpp ${dir}/${name}_2.cpp)
  add_custom_command(
    OUTPUT ${source}
    COMMAND robomill::robomill-gen "${model_file}" --out ${dir} --units 2 --quiet
    DEPENDS robomill::robomill-gen "${model_file}"
    COMMENT "Generating the equations of motion of ${name} (robomill-gen)"
    VERBATIM)
  file(CONFIGURE OUTPUT ${dir}/${name}.h CONTENT
"// Written by robomill_add_model(): the model '${name}' compiled into this program.
#pragma once
#include \"robomill/model_abi.h\"
extern \"C\" const robomill_model_desc* robomill_model_${name}();
")
  target_sources(${target} PRIVATE ${source})
  # Straight-line generated code: about ten times slower at -O0, so -O2 whatever the build type.
  set_source_files_properties(${source} TARGET_DIRECTORY ${target} PROPERTIES COMPILE_OPTIONS -O2)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
  target_link_libraries(${target} PRIVATE robomill::runtime)
endfunction()
