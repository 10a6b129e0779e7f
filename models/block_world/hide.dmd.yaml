# The block-world Hide scene (DESIGN section 7): table, red hand block, an open-bottom
# cover, the small block it hides and one distractor. Only the table is welded; the other
# bodies are free, and a script (systems/block_world_actions.py) says where they are.
directives:
- add_model:
    name: table
    file: package://esec_models/block_world/table.sdf
- add_weld:
    parent: world
    child: table::table
    X_PC:
      translation: [0, 0, -0.02]
- add_model:
    name: hand
    file: package://esec_models/block_world/hand.sdf
- add_model:
    name: cover
    file: package://esec_models/block_world/cover.sdf
- add_model:
    name: block
    file: package://esec_models/block_world/block.sdf
- add_model:
    name: distractor
    file: package://esec_models/block_world/distractor.sdf
