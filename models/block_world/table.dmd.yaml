# The block-world table (DESIGN section 7): its top face is the plane z = 0. The blocks
# of each action are made from their specification (size, colour, shape) when the scene
# is built (diagrams/block_world.py, block_sdf), because every variant sizes them anew.
directives:
- add_model:
    name: table
    file: package://esec_models/block_world/table.sdf
- add_weld:
    parent: world
    child: table::table
    X_PC:
      translation: [0, 0, -0.02]
