# The simulator as a live source (drivers/sim; keys: drivers/source_config.h): session 0 of
# the default 4-session city of `longmap sim city --seed 1`, rendered while it plays, on the sim
# rig (config/sensors/sim.yaml). For longmapd's `source:` key or `longmap record --source`.
source: sim
replay:
  rate: 1.0               # real time; a frame not rendered by its deadline is dropped and
                          # counted, like a camera's. 0: every frame, as fast as it renders
  restamp_to_host: true   # stamps on CLOCK_MONOTONIC; the session's clock maps back for scoring
  prefetch_frames: 4      # frames rendered ahead
sim:
  seed: 1
  sessions: 4             # with appearance_change: session k sees change A * k / (sessions - 1)
  session: 0
  duration_s: 60
  stereo: true
  route: own              # own | shared
  appearance_change: 0.0
  threads: 2              # render threads
