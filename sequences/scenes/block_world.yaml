# The block world of the paper's VR study: the table, one camera in front of it, low
# enough (27 degrees down) to see under a cover's rim until it is nearly down. The action
# (and variant) is chosen on the command line: every block-world action uses this scene.
# timing: where the variant's pauses and phase speeds are drawn from (natural, train or
# shifted; esec_drake.block_world.actions.TIMINGS).
action: hide
variant: 0
timing: natural
directives: package://esec_models/block_world/table.dmd.yaml
perception: camera
camera:
  name: front
  width: 320
  height: 240
  fps: 30
  focal: !FovDegrees { y: 50 }
  z_near: 0.05
  z_far: 3.0
  clipping_near: 0.05
  clipping_far: 3.0
  X_PB:
    translation: [0.0, -0.90, 0.45]
    rotation: !Rpy { deg: [-116.565, 0.0, 0.0] }
  renderer_name: vtk
  renderer_class: !RenderEngineVtkParams { backend: EGL }
  rgb: false
  depth: true
  label: true
noise:
  sigma_m: 0.0
  dropout: 0.0
  seed: 0
