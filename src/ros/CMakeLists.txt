# fusionmap_node, on Debian's ROS 1 (roscpp 1.15): the only code with ROS types in it. Built with
# -DFUSIONMAP_ROS=ON; scripts/setup.sh installs the packages.
find_package(roscpp REQUIRED)
find_package(tf2_ros REQUIRED)
find_package(topic_tools REQUIRED)
find_package(nav_msgs REQUIRED)
find_package(diagnostic_msgs REQUIRED)
add_executable(fusionmap_node fusionmap_node.cpp fusion_node.cpp param_tree.cpp)
target_include_directories(fusionmap_node SYSTEM PRIVATE ${roscpp_INCLUDE_DIRS} ${tf2_ros_INCLUDE_DIRS}
                           ${topic_tools_INCLUDE_DIRS} ${nav_msgs_INCLUDE_DIRS} ${diagnostic_msgs_INCLUDE_DIRS})
target_link_libraries(fusionmap_node PRIVATE fusionmap_fusion ${roscpp_LIBRARIES} ${tf2_ros_LIBRARIES}
                      ${topic_tools_LIBRARIES})
# ROS 1's generated messages use std::allocator<void>::rebind, removed in C++20.
set_target_properties(fusionmap_node PROPERTIES CXX_STANDARD 17)

# fusionmap_mapper_node: the live mapper (mapping/live_mapper.hpp) beside the localization node.
find_package(sensor_msgs REQUIRED)
find_package(std_srvs REQUIRED)
add_executable(fusionmap_mapper_node fusionmap_mapper_node.cpp mapper_node.cpp param_tree.cpp)
target_include_directories(fusionmap_mapper_node SYSTEM PRIVATE ${roscpp_INCLUDE_DIRS} ${tf2_ros_INCLUDE_DIRS}
                           ${topic_tools_INCLUDE_DIRS} ${nav_msgs_INCLUDE_DIRS} ${sensor_msgs_INCLUDE_DIRS}
                           ${std_srvs_INCLUDE_DIRS})
target_link_libraries(fusionmap_mapper_node PRIVATE fusionmap_mapping ${roscpp_LIBRARIES} ${tf2_ros_LIBRARIES}
                      ${topic_tools_LIBRARIES})
set_target_properties(fusionmap_mapper_node PROPERTIES CXX_STANDARD 17)
