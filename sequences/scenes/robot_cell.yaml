# The robot cell of the paper's robot experiment (Figure 8): two iiwa14 arms with
# three-finger hands facing each other over a table with three blocks and four
# bottomless boxes, one RGB-D camera in front of the table looking down at it, low
# (28 degrees) as the block world's, so that it sees a block under a box's rim until
# the box is nearly down.
# Each initial configuration names its model directives and which objects each action
# uses (take_down's `to` is a table spot, x y in metres; push's `by` is in the acting
# robot's own frame: forward, left).
configurations:
  "1":
    directives: package://esec_models/robot_cell/config1.dmd.yaml
    objects: [block_1, block_2, block_3, box_1, box_2, box_3, box_4]
    actions:
      take_down: { object: block_1, to: [0.0, 0.0] }
      hide: { object: box_3, onto: block_3 }
      shake: { object: block_2 }
      push: { object: box_4, by: [0.08, 0.0] }
      put_on_top: { object: block_2, onto: box_2 }
  "2":
    directives: package://esec_models/robot_cell/config2.dmd.yaml
    objects: [block_1, block_2, block_3, box_1, box_2, box_3, box_4]
    actions:
      take_down: { object: block_1, to: [0.10, -0.26] }
      hide: { object: box_3, onto: block_3 }
      shake: { object: box_4 }
      push: { object: box_4, by: [0.08, 0.0] }
      put_on_top: { object: block_2, onto: box_2 }
robots:
  left: { arm: left_iiwa, hand: left_hand, heading_deg: 0.0 }
  right: { arm: right_iiwa, hand: right_hand, heading_deg: 180.0 }
plant:
  # 0.02 s: the boxes' plates are compliant Convex shapes (models/robot_cell/box.sdf),
  # at rest to 0.5 mm for steps up to 0.02 s. The games' chains and outcomes at 0.02 s
  # are nearer those of a 0.005 s step than 0.01 s's were (docs/performance.md,
  # 2026-12-25), the robot matrix succeeds, and the plant costs half of what 0.01 s did.
  time_step: 0.02
  discrete_contact_approximation: sap
  contact_model: hydroelastic_with_fallback
camera:
  name: front
  width: 320
  height: 240
  fps: 30
  focal: !FovDegrees { y: 42 }
  z_near: 0.05
  z_far: 4.0
  clipping_near: 0.05
  clipping_far: 4.0
  X_PB:
    translation: [0.0, -1.05, 0.55]
    rotation: !Rpy { deg: [-117.6, 0.0, 0.0] }
  renderer_name: vtk
  renderer_class: !RenderEngineVtkParams { backend: EGL }
  rgb: false
  depth: true
  label: true
perception: camera
noise:
  sigma_m: 0.0
  dropout: 0.0
  seed: 0
motion:
  average_speed: 0.09
  min_piece_seconds: 0.0  # every piece at the average speed (the paper's rule)
  open_seconds: 1.6
  close_seconds: 0.6      # from the preshape, once the arm has arrived
  sample_spacing: 0.01
grasp_tolerance: 0.015
library: ""  # the template library PATH (as esec study --library); "": the committed one
