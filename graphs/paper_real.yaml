# graphs/paper.yaml for frames from a camera that is not on a wrist: the real
# 640x480 Kinect-class frames of tests/data/real, 0.5-2.1 m away, with the
# gravity of their README and no noise model. A variant (README, "Variants"):
# the paper graph with its source replaced and these parameters set; the
# pipeline itself is the paper graph's.
#
#   graspflow run graphs/paper_real.yaml
#   graspflow run graphs/paper_real.yaml --input tests/data/real/frame_20121214T142255.814212.pcd \
#       --set source.gravity=[-0.0693,0.6900,0.7205]
name: paper_real
base: paper.yaml
nodes:
  - id: source
    type: pcd_source
    params: {path: tests/data/real/milk_cartoon_all_small_clorox.pcd,
             gravity: [-0.0019, 0.8213, 0.5705]}   # the floor normal, from the data's README
set:
  # The room is farther than a reaching hand's 1 m.
  cloud.min_range: 0.3
  cloud.max_range: 3.0
  # The data's README: a 1.5 cm plane threshold (no noise model to derive it from).
  plane.threshold: 0.015
  # What a hand can grasp among what a room shows: hand-sized (<= 40 cm), within
  # 1.3 m, not cut by the depth's border, 400 points at 640x480 (chair casters,
  # a cart and a big carton are not graspable).
  tabletop/segment.min_height: 0.03
  tabletop/segment.max_height: 0.6
  tabletop/segment.max_gap: 0.03
  tabletop/segment.min_points: 400
  tabletop/segment.max_extent: 0.4
  tabletop/segment.max_distance: 1.3
  tabletop/segment.border_margin: 10
  results.path: out/paper_real.jsonl
  overlay.dir: out/overlay_real
  overlay.every: 1
  overlay.scale: 1
