"""The robot: DMPs learned from demonstrations, IK + toppra joint-path timing, the
three-finger hand, grasp welds switched by the simulator's monitor, and the
DmpTrajectorySource that turns a command into a timed arm and hand motion."""
