# A project outside Vantage's tree that uses the installed package
# (tests/package/package_test.sh builds it against a temporary prefix).
cmake_minimum_required(VERSION 3.22)
project(vantage_consumer LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(vantage 0.1 REQUIRED)

add_executable(vantage_consumer main.cc)
target_link_libraries(vantage_consumer PRIVATE vantage::flight vantage::planning)
