"""The block world of the paper's VR study: the ten actions, each a choreography of
minimum-jerk submovements played by ScriptedMotion."""
