# Switchable model parameters that the sources disagree on (darwin-op-model.md §5.3, §12).
# Select one with OdePlantConfig::torso_com_variant (or `model: {torso_com: NAME}` in a scenario);
# an empty selection keeps the value written in darwin-op.urdf (= "webots").
#
# torso_com: the torso ("body" link) centre of mass in the torso link frame (x fwd, y left, z up, m,
# origin on the shoulder-pitch line). Only the COM moves; mass and tensor stay as in the URDF.
torso_com:
  # WB-V8 / WB-cur: (0, -0.08, -0.05) in the Webots frame. Hand-set looking round numbers, but the
  # value the ROBOTIS gait has been run with in ODE. Whole-body zero-pose COM (-0.0191, 0, 0.2141).
  webots: [-0.05, 0.0, -0.08]
  # ROBOTIS CAD value as carried by the HUMA and DART models, (-0.003053, -0.038651, -0.019268) in
  # the y-up frame, lateral part zeroed as DART does. Whole-body COM about (-0.009, 0, 0.228).
  cad: [-0.019268, 0.0, -0.038651]
