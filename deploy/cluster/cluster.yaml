# Ray cluster launcher file, on-prem ("local") provider: head and workers by IP.
#   ray up deploy/cluster/cluster.yaml        # starts Ray on every machine over SSH
#   ray attach deploy/cluster/cluster.yaml    # then: cd tether && .venv/bin/tether train --config laptop --address auto
# The rig laptop is NOT listed here: it joins by hand with the `rig` resource (see README, "Laptop or cluster").
cluster_name: tether
provider:
  type: local
  head_ip: 192.0.2.10            # replace with your head node
  worker_ips: [192.0.2.11]       # replace with your sim workers
auth:
  ssh_user: tether
  ssh_private_key: ~/.ssh/id_ed25519
min_workers: 1
max_workers: 1
upscaling_speed: 1.0
idle_timeout_minutes: 60
# Token authentication stays on: the head's token is copied to every node before Ray starts there.
file_mounts:
  "~/.ray/auth_token": "~/.ray/auth_token"
  "~/tether": "."
rsync_exclude: [".venv", "runs", "*.rrd", ".git"]
setup_commands:
  - cd ~/tether && make venv
head_start_ray_commands:
  - ray stop
  - RAY_AUTH_MODE=token ~/tether/.venv/bin/ray start --head --port=6379 --include-dashboard=false --disable-usage-stats
worker_start_ray_commands:
  - ray stop
  - RAY_AUTH_MODE=token ~/tether/.venv/bin/ray start --address=$RAY_HEAD_IP:6379 --disable-usage-stats
