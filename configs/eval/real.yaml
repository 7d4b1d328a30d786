# Real depth from four sensors (Kinect v1, RealSense SR300 and F200; see
# tests/data/real_devset/README.md for sources, licences and label accuracy),
# scored against hand-made ground truth with the same graph as the simulator:
#
#   graspflow eval --suite configs/eval/real.yaml --report DIR
#
# No figure here is tuned to a recording. The two scenes wholly beyond the
# paper's 1 m range take the camera's own range (`cloud.max_range=0`:
# tum_source's 10 m when camera.yaml gives none), so a wall at 5 m decides the
# mode; it is not the graph's default (graphs/paper.yaml says why). Objects
# are graded within the same 1 m (`eval --object-range`), so the bottles at
# 1.3-1.6 m are scored for the mode only. `expect` holds today's floors, so a
# regression fails `--check`; the targets are accuracy 0.98, recall and
# precision 0.9.
name: real
graph: ../../graphs/paper.yaml
sequences:
  - {name: TUM desk (Kinect v1), input: ../../tests/data/real_devset/tum_fr1_xyz_desk,
     expect: {accuracy: 0.9}}
  - {name: ARC tote view 0 (SR300), input: ../../tests/data/real_devset/arc_tote_cam0,
     expect: {accuracy: 0.99}}
  - {name: ARC tote view 1 (SR300), input: ../../tests/data/real_devset/arc_tote_cam1,
     expect: {accuracy: 0.99}}
  - {name: APC shelf bin (F200), input: ../../tests/data/real_devset/apc_shelf_bin}
  - {name: office door at 5 m (Kinect v1), input: ../../tests/data/real_devset/pcl_office_door,
     set: ["cloud.max_range=0"], expect: {accuracy: 0.99}}
  - {name: bottles on a floor (Kinect v1), input: ../../tests/data/real_devset/pcl_floor_bottles,
     set: ["cloud.max_range=0"], expect: {accuracy: 0.99}}
