# Ship path planning, second stage (issue 7): ship_path_planning.yaml, but reaching the target (100 m)
# ends the episode with a bonus of 100. The first stage's policy circles targets 1.0-1.5 km away at
# 100-250 m (inside its turning circle) because the Gaussian pays nearly as much there as at the target;
# the bonus pays only for arriving. Started from the shipped first-stage checkpoint (see its README).
extends: ship_path_planning
env:
  kwargs:
    goal:
      terminate_on_success: true
      success_bonus: 100.0
run:
  best_by: success
