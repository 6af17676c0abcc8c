#!/usr/bin/env bash
# The planar engine live: a simulated run of the paper robot written as the bag its drivers would
# record (sensors-to-bag --fusion-config: the wheels as fuse's own wheel measurements, gyro and
# accelerometer on their own topics, the fixes' times in timestamp_ms) is played in real time into
# fusionmap_node with config/fusionmap_node_planar.yaml; `rosbag record` of its estimates and /tf;
# then check_planar_output compares them with `fusionmap fuse --sorted` on the dataset.
#   node_planar.sh NODE CHECKER FUSIONMAP PARAMS.yaml FUSION_CONFIG.yaml WORKDIR
set -euo pipefail
source "$(dirname "$0")/ros_test_env.sh"
node=$1 checker=$2 fusionmap=$3 params=$4 fusion_config=$5 work=$6
rm -rf "$work" && mkdir -p "$work"
cd "$work"
"$fusionmap" simulate --scenario paper_v030_w078 --seed 5 --duration 20 --out sim > sim.log 2>&1
"$fusionmap" sensors-to-bag sim --out sensors.bag --fusion-config "$fusion_config" > bag.log 2>&1
# The shipped parameters with this run's files, and the fixes' device stamps (the bag has them).
sed -e "s|^fusion_config:.*|fusion_config: $fusion_config|" -e "s|^calibration:.*|calibration: $work/sim/calibration.yaml|" \
    -e "s|^ips_stamp:.*|ips_stamp: device|" -e "s|^output_lag:.*|output_lag: 0.5|" "$params" > params.yaml
start_master
rosparam load params.yaml /fusionmap_node
rosparam set /use_sim_time true
"$node" > node.log 2>&1 &
node_pid=$!
pids+=($node_pid)
rosbag record -O published.bag /odometry/filtered /odometry/filtered_map /tf > record.log 2>&1 &
record_pid=$!
pids+=($record_pid)
for t in /odom /camera/gyro/sample /camera/accel/sample /hedge_pos_a; do wait_subscribed $t fusionmap_node; done
wait_subscribed /odometry/filtered_map record
start=$SECONDS
rosbag play -q -d 2 --clock sensors.bag > play.log 2>&1
# The clock on for a second after the bag, so that the last outputs (output_lag behind) come.
advance_clock sensors.bag 40 0.025 0.025
echo "played sensors.bag in real time in $((SECONDS - start)) s"
sleep 1
stop_recorder "$record_pid" published.bag
stop "$node_pid"
sed 's/\x1b\[[0-9;]*m//g' node.log
grep "came after the outputs" node.log || true
"$checker" published.bag sim "$fusion_config"
