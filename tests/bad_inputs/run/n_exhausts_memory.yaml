# Ten million disks snapshotted every strain for 1e4 strain: ~13 TB of snapshots.
system:
  n: 10000000
  lx: 4
run:
  strain: 10000
output:
  snapshot_every: 1
