# PkmIdl.cmake -- generate DDS type support from IDL at build time.
#
#   pkm_add_fastdds_idl(TARGET <name> IDL <file.idl>...
#                       [INCLUDE_PREFIX <dir>]      # e.g. pkm/msg -> #include <pkm/msg/X.h>
#                       [IDL_INCLUDE_DIRS <dir>...] # -I for fastddsgen's preprocessor
#                       [DEPENDS <file>...])        # extra files (IDL #included by the inputs)
#
# Runs fastddsgen (2.x) on each IDL file into <binary dir>/<name>_gen/<INCLUDE_PREFIX>/ and
# builds a library <name> from the generated C++ (X.h, X.cxx, XPubSubTypes.h,
# XPubSubTypes.cxx per X.idl), linked PUBLIC to fastrtps and fastcdr, with the generated root
# as PUBLIC include directory. Generated code is compiled without warnings (our pkm_warnings
# is NOT applied) and is never written to the source tree. The list of generated headers is in
# the target property PKM_IDL_HEADERS and the prefix in PKM_IDL_INCLUDE_PREFIX (for install).
#
#   pkm_add_cyclone_idl(TARGET <name> IDL <file.idl>...)
#
# Runs Cyclone's idlc (via idlc_generate from find_package(CycloneDDS)) and compiles the
# generated C into a STATIC library <name> linked PUBLIC to CycloneDDS::ddsc.
#
# Requires: fastddsgen and a Java runtime at build time (checked at configure time);
# find_package(fastrtps), find_package(fastcdr), find_package(CycloneDDS) done by the caller.

include_guard(GLOBAL)

# --- locate fastddsgen once and check that it runs (it is a Java program) ---------------------
function(_pkm_find_fastddsgen)
  find_program(PKM_FASTDDSGEN_EXECUTABLE NAMES fastddsgen
               DOC "eProsima Fast DDS IDL code generator (fastddsgen 2.x)")
  if(PKM_FASTDDSGEN_VERSION AND _PKM_FASTDDSGEN_CHECKED STREQUAL PKM_FASTDDSGEN_EXECUTABLE)
    return()  # checked in an earlier configure run
  endif()
  if(NOT PKM_FASTDDSGEN_EXECUTABLE)
    message(FATAL_ERROR "fastddsgen not found (Debian: apt-get install fastddsgen). "
                        "Set PKM_FASTDDSGEN_EXECUTABLE to its path.")
  endif()
  # The Debian wrapper is `exec java -jar fastddsgen.jar`; without a Java runtime it exits
  # non-zero with no message at all, so probe it here rather than fail obscurely at build time.
  execute_process(COMMAND "${PKM_FASTDDSGEN_EXECUTABLE}" -version
                  RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(NOT _rc EQUAL 0 OR NOT _out MATCHES "fastddsgen version ([0-9]+\\.[0-9]+\\.[0-9]+)")
    message(FATAL_ERROR "${PKM_FASTDDSGEN_EXECUTABLE} -version failed (rc=${_rc}): ${_out}${_err}\n"
                        "fastddsgen needs a Java runtime (apt-get install default-jre-headless).")
  endif()
  set(_ver "${CMAKE_MATCH_1}")
  # The OUTPUT list below is that of fastddsgen 2.x; 3.x emits other files (.hpp, CdrAux, ...).
  if(NOT _ver VERSION_GREATER_EQUAL 2.0 OR NOT _ver VERSION_LESS 3.0)
    message(FATAL_ERROR "fastddsgen ${_ver} found; PkmIdl.cmake supports 2.x (Fast DDS 2.x).")
  endif()
  set(PKM_FASTDDSGEN_VERSION "${_ver}" CACHE INTERNAL "fastddsgen version")
  set(_PKM_FASTDDSGEN_CHECKED "${PKM_FASTDDSGEN_EXECUTABLE}" CACHE INTERNAL "fastddsgen checked")
  message(STATUS "fastddsgen ${_ver}: ${PKM_FASTDDSGEN_EXECUTABLE}")
endfunction()

function(pkm_add_fastdds_idl)
  cmake_parse_arguments(PARSE_ARGV 0 ARG "" "TARGET;INCLUDE_PREFIX" "IDL;IDL_INCLUDE_DIRS;DEPENDS")
  if(NOT ARG_TARGET OR NOT ARG_IDL)
    message(FATAL_ERROR "pkm_add_fastdds_idl: TARGET and IDL are required")
  endif()
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "pkm_add_fastdds_idl: unexpected arguments: ${ARG_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT TARGET fastrtps OR NOT TARGET fastcdr)
    message(FATAL_ERROR "pkm_add_fastdds_idl: call find_package(fastrtps) and find_package(fastcdr) first")
  endif()
  _pkm_find_fastddsgen()

  set(_gen_root "${CMAKE_CURRENT_BINARY_DIR}/${ARG_TARGET}_gen")
  if(ARG_INCLUDE_PREFIX)
    set(_out_dir "${_gen_root}/${ARG_INCLUDE_PREFIX}")
  else()
    set(_out_dir "${_gen_root}")
  endif()
  # fastddsgen writes its preprocessed input (<file>.idl.cc) to the temp dir and leaves it
  # there; the default is the system /tmp, shared by every build tree. Keep it in ours.
  set(_tmp_dir "${CMAKE_CURRENT_BINARY_DIR}/${ARG_TARGET}_gen_tmp")

  set(_inc_args "")
  foreach(_dir IN LISTS ARG_IDL_INCLUDE_DIRS)
    get_filename_component(_dir "${_dir}" ABSOLUTE)
    list(APPEND _inc_args -I "${_dir}")
  endforeach()

  set(_all_sources "")
  set(_all_headers "")
  foreach(_idl IN LISTS ARG_IDL)
    get_filename_component(_idl "${_idl}" ABSOLUTE)
    get_filename_component(_name "${_idl}" NAME_WLE)
    set(_headers "${_out_dir}/${_name}.h" "${_out_dir}/${_name}PubSubTypes.h")
    set(_sources "${_out_dir}/${_name}.cxx" "${_out_dir}/${_name}PubSubTypes.cxx")
    # -replace: without it fastddsgen keeps existing (stale) files and only prints INFO.
    # -d: must exist, else it fails ("output directory does not exist").
    # No -typeros2: it would register "pkm::msg::dds_::X_" instead of "pkm::msg::X".
    # No -typeobject: Fast DDS 2.9 matches types by name; Cyclone interop needs nothing more.
    add_custom_command(
      OUTPUT ${_headers} ${_sources}
      COMMAND "${CMAKE_COMMAND}" -E make_directory "${_out_dir}" "${_tmp_dir}"
      COMMAND "${PKM_FASTDDSGEN_EXECUTABLE}" -replace -d "${_out_dir}" -t "${_tmp_dir}"
              ${_inc_args} "${_idl}"
      MAIN_DEPENDENCY "${_idl}"
      DEPENDS ${ARG_DEPENDS} "${CMAKE_CURRENT_FUNCTION_LIST_FILE}"
      COMMENT "fastddsgen: generating C++ type support for ${_name}.idl"
      VERBATIM)
    list(APPEND _all_headers ${_headers})
    list(APPEND _all_sources ${_sources})
  endforeach()

  add_library(${ARG_TARGET} ${_all_sources} ${_all_headers})
  target_link_libraries(${ARG_TARGET} PUBLIC fastrtps fastcdr)
  target_include_directories(${ARG_TARGET} PUBLIC
    "$<BUILD_INTERFACE:${_gen_root}>"
    "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
  target_compile_features(${ARG_TARGET} PUBLIC cxx_std_11)
  # Generated code: no warnings (not ours to fix), usable from shared libraries and plugins.
  target_compile_options(${ARG_TARGET} PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang,AppleClang>:-w>)
  set_target_properties(${ARG_TARGET} PROPERTIES
    POSITION_INDEPENDENT_CODE ON
    PKM_IDL_HEADERS "${_all_headers}"
    PKM_IDL_INCLUDE_PREFIX "${ARG_INCLUDE_PREFIX}")
endfunction()

function(pkm_add_cyclone_idl)
  cmake_parse_arguments(PARSE_ARGV 0 ARG "" "TARGET" "IDL")
  if(NOT ARG_TARGET OR NOT ARG_IDL)
    message(FATAL_ERROR "pkm_add_cyclone_idl: TARGET and IDL are required")
  endif()
  if(NOT COMMAND idlc_generate OR NOT TARGET CycloneDDS::ddsc)
    message(FATAL_ERROR "pkm_add_cyclone_idl: call find_package(CycloneDDS) first")
  endif()
  # idlc_generate() makes an INTERFACE library whose generated .c files are compiled into
  # every consumer (duplicate *_desc symbols if two libraries linking it meet in one
  # executable), and its custom target is not part of `all`. Use it only to run idlc, and
  # compile the C once, always, in a real library. idlc writes into CMAKE_CURRENT_BINARY_DIR
  # (X.h, X.c): keep the fastddsgen output out of that directory, its X.h has the same name.
  set(_gen ${ARG_TARGET}_idlc)
  idlc_generate(TARGET ${_gen} FILES ${ARG_IDL} DEFAULT_EXTENSIBILITY final)
  get_target_property(_outputs ${_gen} INTERFACE_SOURCES)
  add_library(${ARG_TARGET} STATIC ${_outputs})
  add_dependencies(${ARG_TARGET} ${_gen}_generate)
  target_link_libraries(${ARG_TARGET} PUBLIC CycloneDDS::ddsc)
  target_include_directories(${ARG_TARGET} PUBLIC "$<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}>")
  target_compile_options(${ARG_TARGET} PRIVATE $<$<C_COMPILER_ID:GNU,Clang,AppleClang>:-w>)
  set_target_properties(${ARG_TARGET} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()
