# A tiny consumer of the installed damprig package (CI builds it against `cmake --install`).
cmake_minimum_required(VERSION 3.25)
project(damprig_consumer LANGUAGES CXX)
find_package(damprig REQUIRED)
add_executable(damprig_consumer main.cpp)
target_link_libraries(damprig_consumer PRIVATE damprig::reduce)
