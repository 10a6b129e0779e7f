# Robot cell, config2: two KUKA iiwa14 arms with three-finger hands at the ends of a table,
# four bottomless boxes (box_1..box_4) and three blocks (block_1..block_3) on it.
#
# World frame: the table top is the plane z = 0, x along the table's long side.
# left_iiwa's base is at (-0.60, 0, 0) facing +x, right_iiwa's at (+0.60, 0, 0) facing -x
# (yaw 180 deg). Each hand's palm is welded to its arm's iiwa_flange (no offset).
# Home (default_joint_positions) of both arms: q = [0.0, -0.44, 0.0, -1.92, 0.0, 1.66, 0.0]
# (rad): the flange 0.22 m from the arm's base towards the table centre (world x = -/+0.38),
# 0.65 m above the table, hand pointing straight down (fingertips at z = 0.41, |x| >= 0.29),
# fingers open (proximal -0.35, distal 0).
#
# Objects (default_free_body_pose, axis aligned, resting): a box's origin is the centre of
# its outer 0.09 x 0.09 x 0.065 shape (z = 0.0325 on the table), a block's origin its
# centre (z = 0.025 on the table, 0.065 + 0.025 = 0.09 on a box).
# Objects in rows across the table, 0.13 m apart in y, so that the open hand (its finger
# pads 0.15 m apart along the robot's heading, x) comes down on one object without
# touching another; actions that overlap in time in sequences 2 and 3 work two or more
# rows apart, so the two arms keep clear of each other (Figure 8 right):
#   y =  0.26  box_4 at x = 0 (push, shake)
#   y =  0.13  free
#   y =  0.00  box_3 at x = -0.12, block_3 at x = 0.10 (hide)
#   y = -0.13  box_2 at x = -0.08, block_2 at x = 0.10 (put_on_top)
#   y = -0.26  box_1 at x = -0.06 with block_1 on top; take_down puts it at x = 0.10
directives:
- add_model:
    name: table
    file: package://esec_models/robot_cell/table.sdf
- add_weld:
    parent: world
    child: table::table
- add_model:
    name: left_iiwa
    file: package://esec_models/robot_cell/iiwa14.sdf
    default_joint_positions:
      iiwa_joint_1: [0.0]
      iiwa_joint_2: [-0.44]
      iiwa_joint_3: [0.0]
      iiwa_joint_4: [-1.92]
      iiwa_joint_5: [0.0]
      iiwa_joint_6: [1.66]
      iiwa_joint_7: [0.0]
- add_weld:
    parent: world
    child: left_iiwa::iiwa_link_0
    X_PC:
      translation: [-0.6, 0, 0]
      rotation: !Rpy { deg: [0, 0, 0] }
- add_model:
    name: left_hand
    file: package://esec_models/robot_cell/three_finger_hand.sdf
    default_joint_positions:
      finger_a_proximal: [-0.35]
      finger_a_distal: [0.0]
      finger_b_proximal: [-0.35]
      finger_b_distal: [0.0]
      finger_c_proximal: [-0.35]
      finger_c_distal: [0.0]
- add_weld:
    parent: left_iiwa::iiwa_flange
    child: left_hand::palm
- add_model:
    name: right_iiwa
    file: package://esec_models/robot_cell/iiwa14.sdf
    default_joint_positions:
      iiwa_joint_1: [0.0]
      iiwa_joint_2: [-0.44]
      iiwa_joint_3: [0.0]
      iiwa_joint_4: [-1.92]
      iiwa_joint_5: [0.0]
      iiwa_joint_6: [1.66]
      iiwa_joint_7: [0.0]
- add_weld:
    parent: world
    child: right_iiwa::iiwa_link_0
    X_PC:
      translation: [0.6, 0, 0]
      rotation: !Rpy { deg: [0, 0, 180] }
- add_model:
    name: right_hand
    file: package://esec_models/robot_cell/three_finger_hand.sdf
    default_joint_positions:
      finger_a_proximal: [-0.35]
      finger_a_distal: [0.0]
      finger_b_proximal: [-0.35]
      finger_b_distal: [0.0]
      finger_c_proximal: [-0.35]
      finger_c_distal: [0.0]
- add_weld:
    parent: right_iiwa::iiwa_flange
    child: right_hand::palm
- add_model:
    name: box_1
    file: package://esec_models/robot_cell/box.sdf
    default_free_body_pose:
      box:
        translation: [-0.06, -0.26, 0.0325]
        rotation: !Rpy { deg: [0, 0, 0] }
- add_model:
    name: block_1
    file: package://esec_models/robot_cell/block.sdf
    default_free_body_pose:
      block:
        translation: [-0.06, -0.26, 0.09]
        rotation: !Rpy { deg: [0, 0, 0] }
- add_model:
    name: box_2
    file: package://esec_models/robot_cell/box.sdf
    default_free_body_pose:
      box:
        translation: [-0.08, -0.13, 0.0325]
        rotation: !Rpy { deg: [0, 0, 0] }
- add_model:
    name: box_3
    file: package://esec_models/robot_cell/box.sdf
    default_free_body_pose:
      box:
        translation: [-0.12, 0.0, 0.0325]
        rotation: !Rpy { deg: [0, 0, 0] }
- add_model:
    name: box_4
    file: package://esec_models/robot_cell/box.sdf
    default_free_body_pose:
      box:
        translation: [0.0, 0.26, 0.0325]
        rotation: !Rpy { deg: [0, 0, 0] }
- add_model:
    name: block_2
    file: package://esec_models/robot_cell/block.sdf
    default_free_body_pose:
      block:
        translation: [0.1, -0.13, 0.025]
        rotation: !Rpy { deg: [0, 0, 0] }
- add_model:
    name: block_3
    file: package://esec_models/robot_cell/block.sdf
    default_free_body_pose:
      block:
        translation: [0.1, 0.0, 0.025]
        rotation: !Rpy { deg: [0, 0, 0] }
