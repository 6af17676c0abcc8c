#!/usr/bin/env bash
# The shipped launch files parse (roslaunch --dump-params, no master needed), and the parameters
# they give fusionmap_node pass its checks (the planar engine's with the files it names); test2.launch's fuse test2.bag exactly as
# config/robot_localization_test2.yaml does; the rtabmap parameters it loads are what
# `fusionmap rtabmap-params` writes today.
#   launch_files.sh FUSIONMAP SOURCE_DIR WORKDIR
set -euo pipefail
fusionmap=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
cd "$work"
export ROS_HOME=$work/home ROS_LOG_DIR=$work/log
for f in test2 paper_robot paper_robot_rtabmap; do
  roslaunch --dump-params "$src/launch/$f.launch" > "$f.params.yaml"
  "$fusionmap" node-params "$f.params.yaml" --node /fusionmap_node
done
# The planar engine's launch file, with a simulated robot's calibration.yaml.
"$fusionmap" simulate --scenario paper_v030_w039 --seed 1 --duration 2 --out sim > sim.log 2>&1
roslaunch --dump-params "$src/launch/paper_robot_planar.launch" calibration:="$work/sim/calibration.yaml" > planar.params.yaml
"$fusionmap" node-params planar.params.yaml --node /fusionmap_node | tee planar.log
grep -q "the planar filter of" planar.log
# The mapping launch file: its planar node leaves map -> odom to the mapper, whose parameters pass too.
roslaunch --dump-params "$src/launch/paper_robot_mapping.launch" calibration:="$work/sim/calibration.yaml" > mapping.params.yaml
"$fusionmap" node-params mapping.params.yaml --node /fusionmap_node | tee mapping.log
grep -q "but for map -> odom, left to a mapper" mapping.log
grep -q "^/fusionmap_node/publish_map_tf: false" mapping.params.yaml
"$fusionmap" node-params mapping.params.yaml --node /fusionmap_mapper_node --mapper | tee mapper.log
grep -q "odometry /odometry/filtered_map" mapper.log
bag=$src/tests/data/robot_localization/test2.bag
"$fusionmap" fuse-bag "$bag" --node-params test2.params.yaml --node /fusionmap_node --out from_launch.tum
"$fusionmap" fuse-bag "$bag" --config "$src/config/robot_localization_test2.yaml" --out from_config.tum
cmp from_launch.tum from_config.tum
(cd "$src" && "$fusionmap" rtabmap-params --config config/paper_robot.yaml --out "$work/rtabmap_now.yaml")
cmp "$src/config/rtabmap_paper_robot.yaml" rtabmap_now.yaml
grep -q "^/rtabmap/Rtabmap/DetectionRate: '10'" paper_robot_rtabmap.params.yaml
echo "launch files: ok"
