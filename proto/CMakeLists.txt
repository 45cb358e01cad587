# The wire contract: C++ code generated from hopper/v1/*.proto, and the converters every program
# shares (scene proto <-> dem scene keys, sweep expansion, scene hashes, fits on the wire).
set(proto_files hopper/v1/scene.proto hopper/v1/fit.proto hopper/v1/service.proto)
set(generated_dir ${CMAKE_CURRENT_BINARY_DIR})
set(generated_sources)
foreach(proto ${proto_files})
  get_filename_component(stem ${proto} NAME_WE)
  get_filename_component(folder ${proto} DIRECTORY)
  set(out ${generated_dir}/${folder}/${stem})
  set(outputs ${out}.pb.cc ${out}.pb.h)
  if(stem STREQUAL "service")
    list(APPEND outputs ${out}.grpc.pb.cc ${out}.grpc.pb.h)
  endif()
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND protobuf::protoc
      --proto_path=${CMAKE_CURRENT_SOURCE_DIR}
      --cpp_out=${generated_dir}
      --grpc_out=${generated_dir}
      --plugin=protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>
      ${CMAKE_CURRENT_SOURCE_DIR}/${proto}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${proto} protobuf::protoc gRPC::grpc_cpp_plugin
    COMMENT "protoc ${proto}")
  list(APPEND generated_sources ${outputs})
endforeach()

# Generated code does not meet our warning flags; it is compiled without them.
add_library(hopper_proto_generated STATIC ${generated_sources})
target_include_directories(hopper_proto_generated SYSTEM PUBLIC ${generated_dir})
target_compile_options(hopper_proto_generated PRIVATE -w)
target_link_libraries(hopper_proto_generated PUBLIC protobuf::libprotobuf gRPC::grpc++)

# The wire's pieces that know nothing of the solver or the fits (RPC helpers, job states, health),
# for the job store; hopper_proto adds the codecs of scenes, sweeps and fits.
add_library(hopper_wire_core wire/rpc.cpp wire/health.cpp wire/text_enums.cpp)
target_include_directories(hopper_wire_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hopper_wire_core PUBLIC hopper_proto_generated PRIVATE OpenSSL::Crypto)

add_library(hopper_proto wire/scene_codec.cpp wire/sweep_expansion.cpp wire/scene_hash.cpp
  wire/steady_rate.cpp wire/run_summary.cpp wire/scene_values.cpp wire/run_enums.cpp
  wire/fit_codec.cpp
  wire/curve_csv.cpp)
target_include_directories(hopper_proto PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hopper_proto PUBLIC hopper_wire_core hopper_dem hopper_analysis PRIVATE hopper_text)
