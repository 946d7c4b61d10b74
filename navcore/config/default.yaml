# Etiquette navigation stack: the paper's settings (Fang, Xiao, Hsu, Lee).
# Each stage names its implementation (`plugin`) and parameters, as in a nav2 params file.
# `etiquette run --config FILE` and `etiquette serve --config FILE` take a file like this one;
# stages left out keep these defaults.
stack:
  rate: 10.0              # control rate [Hz]
  plan_rate: 2.0          # replanning rate [Hz]
  goal_tolerance: 0.4     # [m]; inside the metric's 0.5 m so odometry drift never leaves a reached goal unscored
  ground_truth_people: false  # ablation: people from the simulator instead of perception

perception:
  plugin: sensors
  detector: {plugin: sim}

prediction:
  plugin: learned         # 20 samples over 2.4 s (0.4 s steps); constant_velocity is the baseline

costmap:
  plugin: fused           # LiDAR obstacle grid + inflation + prediction layer

planner:
  plugin: multipath       # up to 40 anchors, Hausdorff clustering, 3 to 6 candidates

selection:
  selector: {plugin: social}   # vlm | social | shortest | oracle
  fallback: [social, shortest] # tried in order when the selector fails
  reselect_period: 1.0    # ask again this long after an answer [s]
  simulated_latency: 0.0  # extra latency applied to built-in selectors in simulated time [s]
  skip_when_nobody: true  # nobody in view: take the shortest candidate without asking
  max_image_age: 0.6      # newest camera image usable for a request [s]

controller:
  plugin: orca            # ORCA with velocity-guided responsibility, 1.5 m look-ahead
