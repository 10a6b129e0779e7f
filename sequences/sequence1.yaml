# Table 2, sequence 1: take_down, hide, shake, push, put_on_top, on the paper's configuration 1
# (Figure 8: configuration 1 for sequence 1, configuration 2 for sequences 2 and 3).
# The two robots take turns, the left one first; each watches the other through the
# camera and starts its next action when it has recognised the current one.
#   python -m sequences.run sequences/sequence1.yaml [--mode none|sec|esec]
sequence: 1
config: "1"
actions: [take_down, hide, shake, push, put_on_top]
agents: [left, right]
cell: scenes/robot_cell.yaml  # relative to this file
mode: esec
# library: the observer predicts among every class of the block-world library (Table 1's
# moments were found among the ten VR actions); remaining: the actions not yet done
predict_among: library
start_time: 0.5
timeout: 300.0
