# Numbers as text and the closest of known names, shared by every library and program
# (header-only).
add_library(hopper_text INTERFACE)
target_include_directories(hopper_text INTERFACE include)
