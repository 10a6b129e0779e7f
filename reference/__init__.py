"""Package data: the paper's Figure 1 ESEC and Tables 1-2, and the iiwa14's published
kinematics, as JSON."""
