# The hobby path tracer, instrumented (path_tracer) and as it was before (path_tracer_plain: the
# same source without the lines marked "+rayprobe", the "//-rayprobe" originals restored).
add_executable(path_tracer main.cpp)
target_link_libraries(path_tracer PRIVATE rayprobe::core CLI11::CLI11)

file(READ ${CMAKE_CURRENT_SOURCE_DIR}/tracer.hpp instrumented)
string(REGEX REPLACE "[^\n]*// \\+rayprobe\n" "" plain "${instrumented}")
string(REGEX REPLACE "\n([ ]*)//-rayprobe " "\n\\1" plain "${plain}")
set(plain_dir ${CMAKE_CURRENT_BINARY_DIR}/plain)
file(WRITE ${plain_dir}/tracer.hpp.new "${plain}")
file(COPY_FILE ${plain_dir}/tracer.hpp.new ${plain_dir}/tracer.hpp ONLY_IF_DIFFERENT)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tracer.hpp)

add_executable(path_tracer_plain ${plain_dir}/main.cpp)
file(COPY_FILE ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp ${plain_dir}/main.cpp ONLY_IF_DIFFERENT)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
target_compile_definitions(path_tracer_plain PRIVATE PATH_TRACER_PLAIN)
target_link_libraries(path_tracer_plain PRIVATE CLI11::CLI11)
