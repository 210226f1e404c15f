# A program that uses an installed kdrrf: configure with -DCMAKE_PREFIX_PATH=<the install prefix>
# (not needed for the .deb, which installs into /usr).
cmake_minimum_required(VERSION 3.25)
project(kdrrf_example LANGUAGES CXX)

find_package(kdrrf 0.2 REQUIRED)
add_executable(plan_scene plan_scene.cpp)
target_link_libraries(plan_scene PRIVATE kdrrf::kdrrf)
