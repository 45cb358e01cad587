# Report figures: the SVG renderer (standard library only) and a sweep's figures, shared by the
# client's `hopper plot` and the server's dashboard.
add_library(hopper_plot src/svg_plot.cpp src/sweep_figures.cpp)
target_include_directories(hopper_plot PUBLIC include)
target_link_libraries(hopper_plot PUBLIC hopper_analysis hopper_proto PRIVATE hopper_text)
