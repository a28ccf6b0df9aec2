# suma up docs/deploy.example.yaml: the three processes of a deployment on one host (docs/deployment.md).
# Before: a multicast route (ip route add 224.0.0.0/4 dev lo; ip link set lo multicast on) and
# net.core.rmem_max >= 4194304 (sysctl -w net.core.rmem_max=4194304) for the 2 MB scans; `suma up FILE --check`
# says what is missing. Outputs go to build/deployment (ignored by git): delete it before a new run (the
# journal belongs to one odometry run).
lcm: "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"
restart: {max_restarts: 5, backoff_initial_s: 0.5, backoff_max_s: 8}
stop_timeout_s: 60
processes:                      # started in this order, stopped in the reverse one
  - name: graph
    args: [graph, --journal, build/deployment/graph.jnl]   # a new journal per odometry run
    daemon: true                # runs until the others have ended
  - name: odometry
    args: [odometry, --out, build/deployment/odometry, --lossless]
    restart: false              # a restarted odometry would start a new map and a new edge stream
  - name: driver
    args: [driver, build/testdata/2011_09_26/2011_09_26_drive_0048_sync, --lossless]
    restart: false
