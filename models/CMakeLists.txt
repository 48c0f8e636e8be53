# midsize::models — learners that know nothing of soccer: datasets (JSON,
# ARFF, CSV), linear models, M5′ model trees and C4.5 decision trees.
find_package(nlohmann_json 3 REQUIRED)
find_package(Boost REQUIRED)
add_library(midsize_models
  src/dataset.cpp src/linear.cpp src/model_tree.cpp src/decision_tree.cpp src/detail/text.cpp)
add_library(midsize::models ALIAS midsize_models)
target_include_directories(midsize_models
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(midsize_models
  PUBLIC midsize::sim Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json Boost::headers)

midsize_install_library(midsize_models)
