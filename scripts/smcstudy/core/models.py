"""The FMUs the project builds, by role: the one list the study, the reports and the tests
take them from. A test checks it against modelDescription/ (the interfaces' source)."""

PLANT = "SphericalMotor"
# Every controller FMU, each a law of the study's comparison (docs/spec.md section 3).
CONTROLLERS = ["SMC", "SaturationSMC", "PDParallelSMC", "FuzzySMC", "SuperTwistingSMC"]
# Each law's colour in every figure.
COLORS = {"SMC": "tab:red", "SaturationSMC": "tab:blue", "PDParallelSMC": "tab:green", "FuzzySMC": "tab:purple",
          "SuperTwistingSMC": "tab:orange"}
# The parasitic dynamics between controller and plant (docs/spec.md section 6).
PARASITICS = ["Actuator", "Sensor"]
ALL = [PLANT] + CONTROLLERS + PARASITICS
