# nanopb from Debian (libnanopb-dev for the runtime, nanopb for the generator).
# milabot_nanopb_generate(<target> <proto> <options>) generates <name>.pb.c/.pb.h into the build
# tree and builds them as a static library that the master core and the tests link.
find_package(nanopb CONFIG REQUIRED)
find_program(MILABOT_PROTOC protoc REQUIRED)
find_program(MILABOT_NANOPB_PLUGIN protoc-gen-nanopb REQUIRED)

function(milabot_nanopb_generate target proto options)
  get_filename_component(name ${proto} NAME_WE)
  get_filename_component(proto_dir ${proto} DIRECTORY)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/nanopb)
  file(MAKE_DIRECTORY ${out})
  add_custom_command(
    OUTPUT ${out}/${name}.pb.c ${out}/${name}.pb.h
    COMMAND ${MILABOT_PROTOC} --plugin=protoc-gen-nanopb=${MILABOT_NANOPB_PLUGIN}
            -I${proto_dir} "--nanopb_out=--options-file=${options}:${out}" ${proto}
    DEPENDS ${proto} ${options}
    COMMENT "nanopb: generating ${name}.pb.c from ${proto}")
  add_library(${target} STATIC ${out}/${name}.pb.c)
  target_include_directories(${target} PUBLIC ${out})
  target_link_libraries(${target} PUBLIC nanopb::protobuf-nanopb-static milabot_sanitizers)
endfunction()
