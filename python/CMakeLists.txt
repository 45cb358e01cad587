# The Python client (docs/python.md): its gRPC stubs are generated here, at build time, from
# proto/ with Debian's protoc and grpc_python_plugin, into BUILD/python (hopper/v1/*_pb2*.py); the
# package itself is python/hopper_client. Its tests run against a real server and worker.
find_program(HOPPER_GRPC_PYTHON_PLUGIN grpc_python_plugin REQUIRED)
set(stub_dir ${CMAKE_BINARY_DIR}/python)
set(protos scene fit service)
set(stubs)
set(proto_files)
foreach(name IN LISTS protos)
  list(APPEND proto_files ${PROJECT_SOURCE_DIR}/proto/hopper/v1/${name}.proto)
  list(APPEND stubs ${stub_dir}/hopper/v1/${name}_pb2.py ${stub_dir}/hopper/v1/${name}_pb2_grpc.py)
endforeach()
add_custom_command(
  OUTPUT ${stubs}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${stub_dir}
  COMMAND protobuf::protoc -I ${PROJECT_SOURCE_DIR}/proto --python_out=${stub_dir}
          --grpc_python_out=${stub_dir}
          --plugin=protoc-gen-grpc_python=${HOPPER_GRPC_PYTHON_PLUGIN} ${proto_files}
  DEPENDS ${proto_files}
  COMMENT "Generating the Python client's gRPC stubs")
add_custom_target(hopper_python_stubs ALL DEPENDS ${stubs})

if(HOPPER_BUILD_TESTS)
  execute_process(COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/find-python OUTPUT_VARIABLE python
                  OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE found)
  if(NOT found EQUAL 0)
    message(FATAL_ERROR "the Python client's tests need python3-grpcio, python3-protobuf, "
                        "python3-pandas, python3-yaml and python3-pytest (scripts/install-deps)")
  endif()
  add_test(NAME python.client
           COMMAND ${python} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python.client PROPERTIES LABELS integration
    ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;PYTHONPATH=${stub_dir}:${CMAKE_CURRENT_SOURCE_DIR};HOPPER_SERVER_BINARY=$<TARGET_FILE:hopper-server>;HOPPER_WORKER_BINARY=$<TARGET_FILE:hopper-worker>;HOPPER_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()
