#!/usr/bin/env bash
# The live mapper beside the localization node: a rendered run of the paper robot (RGB-D at
# 10 Hz, wheels, IMU, IPS) as its drivers' bags is played in real time through fusionmap_node's
# planar engine (publish_map_tf false) and fusionmap_mapper_node (config/fusionmap_mapper_node.yaml),
# `rosbag record` of /tf and /map; then check_mapper_output compares the TF tree, the grid and the
# map.db the mapper wrote with `fusionmap map` on the same data (fuse --sorted's odometry).
# After the play, the ~pause and ~save services are called: save writes the products beside map.db.
# Then both nodes again, the mapper in localization mode against that map.db, and the bags again:
# frames register to the map, map -> odom is published, and no node is added.
#   node_mapper.sh NODE MAPPER CHECKER FUSIONMAP CLIENT PLANAR_PARAMS MAPPER_PARAMS FUSION_CONFIG WORKDIR
set -euo pipefail
source "$(dirname "$0")/ros_test_env.sh"
node=$1 mapper=$2 checker=$3 fusionmap=$4 client=$5 planar_params=$6 mapper_params=$7 fusion_config=$8 work=$9
rm -rf "$work" && mkdir -p "$work"
cd "$work"
"$fusionmap" simulate --scenario paper_v030_w039 --seed 1 --duration 20 --camera --camera-rate 10 --out sim > sim.log 2>&1
"$fusionmap" sensors-to-bag sim --out sensors.bag --fusion-config "$fusion_config" > bag.log 2>&1
"$fusionmap" dataset-to-bag sim --out camera.bag --compression lz4 > camera_bag.log 2>&1
# What `fusionmap map` makes of the same data.
"$fusionmap" fuse sim --config "$fusion_config" --sorted --out fused.tum > fuse.log 2>&1
"$fusionmap" map sim --odom fused.tum --out offline > map.log 2>&1
sed -e "s|^fusion_config:.*|fusion_config: $fusion_config|" -e "s|^calibration:.*|calibration: $work/sim/calibration.yaml|" \
    -e "s|^ips_stamp:.*|ips_stamp: device|" -e "s|^output_lag:.*|output_lag: 0.5|" \
    -e "s|^publish_map_tf:.*|publish_map_tf: false|" "$planar_params" > planar.yaml
sed -e "s|^calibration:.*|calibration: $work/sim/calibration.yaml|" -e "s|^database:.*|database: $work/map.db|" \
    -e "s|^rgb_topic:.*|rgb_topic: /camera/color/image_raw|" \
    -e "s|^depth_topic:.*|depth_topic: /camera/aligned_depth_to_color/image_raw|" \
    -e "s|^camera_info_topic:.*|camera_info_topic: /camera/color/camera_info|" \
    -e "s|^odom_topic:.*|odom_topic: /odometry/filtered_map|" -e "s|^queue_size:.*|queue_size: 50|" \
    "$mapper_params" > mapper.yaml
start_master
rosparam load planar.yaml /fusionmap_node
rosparam load mapper.yaml /fusionmap_mapper_node
rosparam set /use_sim_time true
"$node" > node.log 2>&1 &
node_pid=$!
pids+=($node_pid)
"$mapper" > mapper.log 2>&1 &
mapper_pid=$!
pids+=($mapper_pid)
rosbag record -O published.bag /tf /map > record.log 2>&1 &
record_pid=$!
pids+=($record_pid)
for t in /odom /camera/gyro/sample /camera/accel/sample /hedge_pos_a; do wait_subscribed $t fusionmap_node; done
for t in /camera/color/image_raw /camera/aligned_depth_to_color/image_raw /camera/color/camera_info /odometry/filtered_map; do
  wait_subscribed $t fusionmap_mapper_node
done
wait_subscribed /map record
start=$SECONDS
rosbag play -q -d 2 --clock sensors.bag camera.bag > play.log 2>&1
# The clock on after the bags, so that the last estimates (output_lag behind) and frames come.
advance_clock sensors.bag 40 0.025 0.025
echo "played sensors.bag and camera.bag in real time in $((SECONDS - start)) s"
sleep 2
"$client" pause /fusionmap_mapper_node/pause on
"$client" save /fusionmap_mapper_node/save
for f in cloud.ply grid.pgm grid.yaml optimized.tum; do [ -s "$f" ] || { echo "save wrote no $f" >&2; exit 1; }; done
echo "saved: $(grep -vc '^#' optimized.tum) nodes in optimized.tum"
stop_recorder "$record_pid" published.bag
stop "$mapper_pid" "$node_pid"
sed 's/\x1b\[[0-9;]*m//g' mapper.log | grep -v "^\s*$"
grep "nodes" map.log | head -3 || true
nodes_before=$("$fusionmap" map-info map.db | grep -o '[0-9]* nodes' | head -1)
"$checker" published.bag map.db offline

# Localization against the map just made.
rosparam set /fusionmap_mapper_node/localization true
"$node" > node_loc.log 2>&1 &
node_pid=$!
pids+=($node_pid)
"$mapper" > mapper_loc.log 2>&1 &
mapper_pid=$!
pids+=($mapper_pid)
for t in /odom /hedge_pos_a; do wait_subscribed $t fusionmap_node; done
for t in /camera/color/image_raw /odometry/filtered_map; do wait_subscribed $t fusionmap_mapper_node; done
rosbag play -q -d 2 --clock sensors.bag camera.bag > play_loc.log 2>&1
advance_clock sensors.bag 40 0.025 0.025
sleep 1
stop "$mapper_pid" "$node_pid"
sed 's/\x1b\[[0-9;]*m//g' mapper_loc.log | grep -E "localiz" || true
grep -q "localized in the map at t =" mapper_loc.log
registered=$(grep -o "[0-9]* of [0-9]* frames tried registered" mapper_loc.log | awk '{print $1}')
[ "${registered:-0}" -ge 5 ] || { echo "localization: only ${registered:-0} frames registered" >&2; exit 1; }
nodes_after=$("$fusionmap" map-info map.db | grep -o '[0-9]* nodes' | head -1)
echo "map.db: $nodes_before before localization, $nodes_after after"
[ "$nodes_before" = "$nodes_after" ]
