# The results plan: every row of `tether results`, stated before anything was flown.
# Seeds: the test seeds below (9 000 001 and up) were fixed on 2026-12-18 before any flight with them. They
# are disjoint from every seed used so far for training (run.seed 0, 1), selection (the in-run evaluation's
# 12345, the validation suites' 123, the 50-episode checks of seed 1), the shipped test suites (seed 7) and
# the shipped-policy checks (seeds 0, 1, 2, 3). They are flown only for this table, never to pick a
# checkpoint. A rig-envelope row flies the same seed as its trained-cast row (paired episodes).
# Ship suites are drawn at run time, deterministically, by envs.ship.scenarios (random_scenarios,
# layout_scenarios); tests/deploy/studies/test_results.py checks they share nothing with the shipped ones.
fixed_on: "2026-12-18"
statement: >-
  Test seeds fixed on 2026-12-18 before any flight; flown only for this table. A headline needs >= 3
  training seeds (their mean and range, and each seed's interval); a row of one training seed is not one.
bootstrap_seed: 0
throttles_us: [1100, 1200, 1300, 1400, 1500, 1600, 1700, 1800, 1900]
quick:
  rows: [ship-seed, mav-free-flight-5hz, envelope-waypoint-5hz]
  episodes: 6
rows:
  - name: ship-seed
    policies: [Ship-PathPlanning-v0]
    what: "Ship-PathPlanning-v0: the thesis' 3 targets (fixed suite, no seed), within 100 m"
    metric: success_rate
    test: {suite: ship-seed}
    goal: {text: "3/3 (thesis: 0/3)", at_least: 1.0}
    baselines: [random, straight, full_rudder, steer_to_target]
    sb3: "3/3 (recorded, not re-flown: deploy/studies/RESULTS.md, SB3 peer)"
  - name: ship-path-planning
    policies: [Ship-PathPlanning-v0]
    what: "Ship-PathPlanning-v0: 200 random targets 1-3 km, within 100 m"
    metric: success_rate
    test: {suite: random, episodes: 200, seed: 9000001}
    goal: {text: ">= 95 %", at_least: 0.95}
    baselines: [random, straight, full_rudder, steer_to_target]
    sb3: "81 % of the shipped 200 (recorded, not re-flown: deploy/studies/RESULTS.md, SB3 peer)"
  # Three training seeds of two recipes, 15 min of run time each, best/ picked on the validation suite
  # (rules: deploy/studies/logs/rules_2026-12-18_path_planning_seeds.md, committed before any test flight).
  # The same test draws as the shipped policy's rows above, so the rows are paired.
  - name: ship-seed-fast
    policies: [Ship-PathPlanning-v0-fast/seed0, Ship-PathPlanning-v0-fast/seed1, Ship-PathPlanning-v0-fast/seed2]
    what: "Ship-PathPlanning-v0, fast recipe (TD3, C51 critic, 256 ships, batch 1024), 15 min: the thesis' 3 targets, within 100 m"
    metric: success_rate
    test: {suite: ship-seed}
    goal: {text: "3/3 (thesis: 0/3)", at_least: 1.0}
    baselines: [random, straight, full_rudder, steer_to_target]
  - name: ship-path-planning-fast
    policies: [Ship-PathPlanning-v0-fast/seed0, Ship-PathPlanning-v0-fast/seed1, Ship-PathPlanning-v0-fast/seed2]
    what: "Ship-PathPlanning-v0, fast recipe (TD3, C51 critic, 256 ships, batch 1024), 15 min: 200 random targets 1-3 km, within 100 m"
    metric: success_rate
    test: {suite: random, episodes: 200, seed: 9000001}
    goal: {text: ">= 95 %", at_least: 0.95}
    baselines: [random, straight, full_rudder, steer_to_target]
  - name: ship-seed-thesis-ddpg
    policies: [Ship-PathPlanning-v0-thesis-ddpg/seed0, Ship-PathPlanning-v0-thesis-ddpg/seed1, Ship-PathPlanning-v0-thesis-ddpg/seed2]
    what: "Ship-PathPlanning-v0, the ship thesis' DDPG (400-300, its lr, tau, batch 64 and reward), 15 min: the thesis' 3 targets, within 100 m"
    metric: success_rate
    test: {suite: ship-seed}
    goal: {text: "3/3 (thesis: 0/3)", at_least: 1.0}
    baselines: [random, straight, full_rudder, steer_to_target]
  - name: ship-path-planning-thesis-ddpg
    policies: [Ship-PathPlanning-v0-thesis-ddpg/seed0, Ship-PathPlanning-v0-thesis-ddpg/seed1, Ship-PathPlanning-v0-thesis-ddpg/seed2]
    what: "Ship-PathPlanning-v0, the ship thesis' DDPG (400-300, its lr, tau, batch 64 and reward), 15 min: 200 random targets 1-3 km, within 100 m"
    metric: success_rate
    test: {suite: random, episodes: 200, seed: 9000001}
    goal: {text: ">= 95 %", at_least: 0.95}
    baselines: [random, straight, full_rudder, steer_to_target]
  - name: ship-obstacle-avoidance
    policies: [Ship-ObstacleAvoidance-v0]
    what: "Ship-ObstacleAvoidance-v0: 200 generated layouts, 600 s without contact"
    metric: success_rate
    test: {suite: layouts, episodes: 200, seed: 9000002}
    goal: {text: ">= 95 %", at_least: 0.95}
    baselines: [random, straight, full_rudder]
  # Three fresh training seeds of the shipped recipe (24 rays), 15 min each, and the same recipe with the
  # thesis' 4 rays (rules: deploy/studies/logs/rules_2026-12-24_obstacle_avoidance_seeds.md, committed
  # before any training). The same test draw as the shipped policy's row above, so the rows are paired.
  - name: ship-obstacle-avoidance-seeds
    policies: [Ship-ObstacleAvoidance-v0-24rays/seed1, Ship-ObstacleAvoidance-v0-24rays/seed2, Ship-ObstacleAvoidance-v0-24rays/seed3]
    what: "Ship-ObstacleAvoidance-v0, the shipped recipe (24 rays), seeds 1-3, 15 min: 200 generated layouts, 600 s without contact"
    metric: success_rate
    test: {suite: layouts, episodes: 200, seed: 9000002}
    goal: {text: ">= 95 %", at_least: 0.95}
    baselines: [random, straight, full_rudder]
  - name: ship-obstacle-avoidance-4rays
    policies: [Ship-ObstacleAvoidance-v0-4rays/seed1, Ship-ObstacleAvoidance-v0-4rays/seed2, Ship-ObstacleAvoidance-v0-4rays/seed3]
    what: "Ship-ObstacleAvoidance-v0, the thesis' 4 range sensors (else the shipped recipe), seeds 1-3, 15 min: 200 generated layouts, 600 s without contact"
    metric: success_rate
    test: {suite: layouts, episodes: 200, seed: 9000002}
    goal: {text: ">= 95 %", at_least: 0.95}
    baselines: [random, straight, full_rudder]
  # Layouts unlike the training generator's (envs/ship/unseen_layouts.py: narrow and bent channels,
  # jetties, a breakwater's gap; rules: deploy/studies/logs/rules_2026-12-24_unseen_layouts.md, committed
  # before any flight).
  - name: ship-obstacle-avoidance-unseen
    policies: [Ship-ObstacleAvoidance-v0]
    what: "Ship-ObstacleAvoidance-v0: 100 layouts unlike the training generator's (narrow, bent, jetties, a gap), 600 s without contact"
    metric: success_rate
    test: {suite: unseen, episodes: 100, seed: 9000004}
    goal: {text: ">= 95 %", at_least: 0.95}
    baselines: [random, straight, full_rudder]
  - name: ship-obstacle-avoidance-unseen-seeds
    policies: [Ship-ObstacleAvoidance-v0-24rays/seed1, Ship-ObstacleAvoidance-v0-24rays/seed2, Ship-ObstacleAvoidance-v0-24rays/seed3]
    what: "Ship-ObstacleAvoidance-v0, the shipped recipe (24 rays), seeds 1-3, 15 min: 100 layouts unlike the training generator's, 600 s without contact"
    metric: success_rate
    test: {suite: unseen, episodes: 100, seed: 9000004}
    goal: {text: ">= 95 %", at_least: 0.95}
    baselines: [random, straight, full_rudder]
  - name: ship-docking
    policies: [Ship-Docking-v0]
    what: "Ship-Docking-v0: 200 pier layouts, reach the berth"
    metric: success_rate
    test: {suite: piers, episodes: 200, seed: 9000003}
    goal: {text: ">= 90 %", at_least: 0.90}
    baselines: [random, straight, full_rudder, steer_to_target]
  - name: mav-string-climb-20hz
    policies: [MAV-StringClimb-v0]
    what: "MAV-StringClimb-v0, 20 Hz, randomised: mean return of 200 episodes"
    metric: mean_return
    test: {episodes: 200, seed: 9000011}
    goal: {text: ">= 3 x the best fixed throttle", weights: {best_fixed_throttle: 3.0}}
    baselines: [random, best_fixed_throttle, attitude_pd]
    pd_height_m: 2.0
  - name: mav-string-climb-5hz
    policies: [MAV-StringClimb-v0-5hz]
    what: "MAV-StringClimb-v0, 5 Hz, randomised: mean return of 200 episodes"
    metric: mean_return
    test: {episodes: 200, seed: 9000012}
    goal: {text: ">= 3 x the best fixed throttle", weights: {best_fixed_throttle: 3.0}}
    baselines: [random, best_fixed_throttle, attitude_pd]
    pd_height_m: 1.3
  # The MAV report's DDPG (512-256-128, its upward-velocity reward), three training seeds of 900 s (rules,
  # committed before any training: deploy/studies/logs/rules_2026-12-24_mav_report_ddpg.md). Flown on the
  # 5 Hz row's episodes and scored on that row's reward (the StringClimbGoal defaults: height held, wear
  # and crash penalties), so the two rows share one measure.
  - name: mav-string-climb-5hz-report-ddpg
    policies: [MAV-StringClimb-v0-5hz-report-ddpg/seed1, MAV-StringClimb-v0-5hz-report-ddpg/seed2, MAV-StringClimb-v0-5hz-report-ddpg/seed3]
    what: "MAV-StringClimb-v0, 5 Hz, randomised, the MAV report's DDPG and reward, seeds 1-3, 15 min: mean return (height reward) of 200 episodes"
    metric: mean_return
    test: {episodes: 200, seed: 9000012}
    goal: {text: ">= 3 x the best fixed throttle", weights: {best_fixed_throttle: 3.0}}
    baselines: [random, best_fixed_throttle, attitude_pd]
    pd_height_m: 1.3
    env_overrides: {goal: {height_weight: 1.0, climb_weight: 0.0, wear_weight: 0.05, crash_penalty: 10.0}}
  # One change from the report's set-up: TD3 in place of DDPG (rules, committed before any training:
  # deploy/studies/logs/rules_2026-12-24_mav_report_td3.md). The same episodes and measure.
  - name: mav-string-climb-5hz-report-td3
    policies: [MAV-StringClimb-v0-5hz-report-td3/seed1, MAV-StringClimb-v0-5hz-report-td3/seed2, MAV-StringClimb-v0-5hz-report-td3/seed3]
    what: "MAV-StringClimb-v0, 5 Hz, randomised, the MAV report's set-up with TD3 in place of DDPG, seeds 1-3, 15 min: mean return (height reward) of 200 episodes"
    metric: mean_return
    test: {episodes: 200, seed: 9000012}
    goal: {text: ">= 3 x the best fixed throttle", weights: {best_fixed_throttle: 3.0}}
    baselines: [random, best_fixed_throttle, attitude_pd]
    pd_height_m: 1.3
    env_overrides: {goal: {height_weight: 1.0, climb_weight: 0.0, wear_weight: 0.05, crash_penalty: 10.0}}
  # One change from the report's set-up: the shipped height reward in place of its upward velocity (rules,
  # committed before any training: deploy/studies/logs/rules_2026-12-24_mav_report_height.md).
  - name: mav-string-climb-5hz-report-height
    policies: [MAV-StringClimb-v0-5hz-report-height/seed1, MAV-StringClimb-v0-5hz-report-height/seed2, MAV-StringClimb-v0-5hz-report-height/seed3]
    what: "MAV-StringClimb-v0, 5 Hz, randomised, the MAV report's DDPG with the height reward in place of its own, seeds 1-3, 15 min: mean return (height reward) of 200 episodes"
    metric: mean_return
    test: {episodes: 200, seed: 9000012}
    goal: {text: ">= 3 x the best fixed throttle", weights: {best_fixed_throttle: 3.0}}
    baselines: [random, best_fixed_throttle, attitude_pd]
    pd_height_m: 1.3
    env_overrides: {goal: {height_weight: 1.0, climb_weight: 0.0, wear_weight: 0.05, crash_penalty: 10.0}}
  # One change from the report's set-up: 3-step returns in place of 1-step ones (rules, committed before
  # any training: deploy/studies/logs/rules_2026-12-24_mav_report_nstep.md).
  - name: mav-string-climb-5hz-report-nstep
    policies: [MAV-StringClimb-v0-5hz-report-nstep/seed1, MAV-StringClimb-v0-5hz-report-nstep/seed2, MAV-StringClimb-v0-5hz-report-nstep/seed3]
    what: "MAV-StringClimb-v0, 5 Hz, randomised, the MAV report's DDPG with 3-step returns, seeds 1-3, 15 min: mean return (height reward) of 200 episodes"
    metric: mean_return
    test: {episodes: 200, seed: 9000012}
    goal: {text: ">= 3 x the best fixed throttle", weights: {best_fixed_throttle: 3.0}}
    baselines: [random, best_fixed_throttle, attitude_pd]
    pd_height_m: 1.3
    env_overrides: {goal: {height_weight: 1.0, climb_weight: 0.0, wear_weight: 0.05, crash_penalty: 10.0}}
  - name: mav-string-climb-5hz-tilt80
    policies: [MAV-StringClimb-v0-5hz-tilt80]
    what: "MAV-StringClimb-v0, 5 Hz, randomised, episodes end past 80 deg tilt: mean return of 200 episodes"
    metric: mean_return
    test: {episodes: 200, seed: 9000013}
    goal: {text: ">= 3 x the best fixed throttle", weights: {best_fixed_throttle: 3.0}}
    baselines: [random, best_fixed_throttle, attitude_pd]
    pd_height_m: 1.3
  - name: mav-cylinder-climb-10hz
    policies: [MAV-CylinderClimb-v0]
    what: "MAV-CylinderClimb-v0, 10 Hz, randomised: mean return of 200 episodes"
    metric: mean_return
    test: {episodes: 200, seed: 9000014}
    goal:
      text: "(ours - random) >= 3 x (best fixed throttle - random)"
      weights: {best_fixed_throttle: 3.0, random: -2.0}
    baselines: [random, best_fixed_throttle, attitude_pd]
    pd_height_m: 2.0
  - name: mav-free-flight-5hz
    policies: [MAV-FreeFlight-v0]
    what: "MAV-FreeFlight-v0, 5 Hz, nominal: 10 s of free flight held, 200 episodes"
    metric: survival_rate
    test: {episodes: 200, seed: 9000015}
    goal: {text: ">= 80 %", at_least: 0.80}
    baselines: [random, best_fixed_throttle, attitude_pd]
    pd_height_m: 1.2
  # Three fresh training seeds of the shipped free-flight recipe, nominal and under the env's default
  # randomisation (rules: deploy/studies/logs/rules_2026-12-24_free_flight_seeds.md, committed before any
  # training). The nominal row flies the shipped row's episodes (paired); test seed 9 000 018 was fixed in
  # those rules, before any flight with it.
  - name: mav-free-flight-5hz-seeds
    policies: [MAV-FreeFlight-v0-5hz-nominal/seed1, MAV-FreeFlight-v0-5hz-nominal/seed2, MAV-FreeFlight-v0-5hz-nominal/seed3]
    what: "MAV-FreeFlight-v0, 5 Hz, nominal, the shipped recipe, seeds 1-3, 15 min: 10 s of free flight held, 200 episodes"
    metric: survival_rate
    test: {episodes: 200, seed: 9000015}
    goal: {text: ">= 80 %", at_least: 0.80}
    baselines: [random, best_fixed_throttle, attitude_pd]
    pd_height_m: 1.2
  - name: mav-free-flight-5hz-randomised-seeds
    policies: [MAV-FreeFlight-v0-5hz-randomised/seed1, MAV-FreeFlight-v0-5hz-randomised/seed2, MAV-FreeFlight-v0-5hz-randomised/seed3]
    what: "MAV-FreeFlight-v0, 5 Hz, randomised (else the shipped recipe), seeds 1-3, 15 min: 10 s of free flight held, 200 episodes"
    metric: survival_rate
    test: {episodes: 200, seed: 9000018}
    goal: {text: ">= 80 %", at_least: 0.80}
    baselines: [random, best_fixed_throttle, attitude_pd]
    pd_height_m: 1.2
  - name: mav-waypoint-10hz
    policies: [MAV-Waypoint-v0]
    what: "MAV-Waypoint-v0, 10 Hz, nominal: 5 s within 0.1 m of the waypoint, 200 episodes"
    metric: success_rate
    test: {episodes: 200, seed: 9000016}
    goal: {text: ">= 80 %", at_least: 0.80}
    baselines: [random, best_fixed_throttle]
  - name: mav-waypoint-5hz
    policies: [MAV-Waypoint-v0-5hz]
    what: "MAV-Waypoint-v0, 5 Hz, nominal: 5 s within 0.1 m of the waypoint, 200 episodes"
    metric: success_rate
    test: {episodes: 200, seed: 9000017}
    goal: {text: ">= 80 %", at_least: 0.80}
    baselines: [random, best_fixed_throttle]
  # Inside the rig's action envelope: the same policies and episodes, only the envelope changed
  # (min(200 us, 1000 us/s x dt) per step, whole microseconds, no motor reversal without a hold; the
  # PPM-frame wait left out, as in the README's envelope table). New rows: the ones above stand.
  - name: envelope-string-climb-5hz-tilt80
    cast: rig envelope
    policies: [MAV-StringClimb-v0-5hz-tilt80]
    what: "MAV-StringClimb-v0, 5 Hz, 80 deg tilt, rig envelope: mean return of 200 episodes"
    metric: mean_return
    test: {episodes: 200, seed: 9000013}
    goal: {text: ">= 3 x the best fixed throttle", weights: {best_fixed_throttle: 3.0}}
    baselines: [random, best_fixed_throttle, attitude_pd]
    pd_height_m: 1.3
    env_overrides: {config: {action: {envelope: rig}}}
  - name: envelope-string-climb-5hz
    cast: rig envelope
    policies: [MAV-StringClimb-v0-5hz]
    what: "MAV-StringClimb-v0, 5 Hz, rig envelope: mean return of 200 episodes"
    metric: mean_return
    test: {episodes: 200, seed: 9000012}
    goal: {text: ">= 3 x the best fixed throttle", weights: {best_fixed_throttle: 3.0}}
    baselines: [random, best_fixed_throttle, attitude_pd]
    pd_height_m: 1.3
    env_overrides: {config: {action: {envelope: rig}}}
  - name: envelope-free-flight-5hz
    cast: rig envelope
    policies: [MAV-FreeFlight-v0]
    what: "MAV-FreeFlight-v0, 5 Hz, rig envelope: 10 s of free flight held, 200 episodes"
    metric: survival_rate
    test: {episodes: 200, seed: 9000015}
    goal: {text: ">= 80 %", at_least: 0.80}
    baselines: [random, best_fixed_throttle, attitude_pd]
    pd_height_m: 1.2
    env_overrides: {config: {action: {envelope: rig}}}
  - name: envelope-waypoint-5hz
    cast: rig envelope
    policies: [MAV-Waypoint-v0-5hz]
    what: "MAV-Waypoint-v0, 5 Hz, rig envelope: 5 s within 0.1 m of the waypoint, 200 episodes"
    metric: success_rate
    test: {episodes: 200, seed: 9000017}
    goal: {text: ">= 80 %", at_least: 0.80}
    baselines: [random, best_fixed_throttle]
    env_overrides: {config: {action: {envelope: rig}}}
  # Retrained inside the rig's envelope, with the PPM-frame wait (one training seed; rules, with this row
  # stated before any flight: deploy/studies/logs/rules_2026-12-18_climb5_envelope.md). The tilt80 rows'
  # test episodes; the cast is pinned here rather than left to the env's defaults.
  - name: envelope-string-climb-5hz-retrained
    cast: rig envelope
    policies: [MAV-StringClimb-v0-5hz-envelope]
    what: "MAV-StringClimb-v0, 5 Hz, 80 deg tilt, retrained inside the rig envelope (with the PPM-frame wait): mean return of 200 episodes"
    metric: mean_return
    test: {episodes: 200, seed: 9000013}
    goal: {text: ">= 3 x the best fixed throttle", weights: {best_fixed_throttle: 3.0}}
    baselines: [random, best_fixed_throttle, attitude_pd]
    pd_height_m: 1.3
    env_overrides: {config: {action: {envelope: rig, ppm_frame_s: 0.0225}}}
