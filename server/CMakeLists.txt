add_library(hopper_store sqlite.cpp job_store.cpp)
target_include_directories(hopper_store PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hopper_store PUBLIC hopper_proto SQLite::SQLite3 PRIVATE OpenSSL::Crypto)
