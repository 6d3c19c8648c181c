navgraph: 1
description: a chain of test nodes with a join, vars and overrides
vars: {count: 10}
nodes:
  src: {type: test.source, params: {count: "${count}"}}
  imu: {type: test.imu_source}
  pass: {type: test.pass, concurrency: parallel, on_error: skip}
  join: {type: test.join_sink, join: {policy: nearest, tolerance_s: 0.02}}
edges:
  - src.out -> pass.in
  - {from: pass.out, to: join.cloud, queue: 8, policy: block}
  - imu.out -> join.imu
