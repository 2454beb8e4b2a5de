# yaml-language-server: $schema=../schemas/skill.schema.json
# Calibration run for the contact-state estimator's settings (docs/estimation.md, "Settings on real
# signals"): what an engineer records on the robot before choosing detection thresholds. The arm holds
# the approach pose with the Wiggle/Push impedance (Table I) for 5 s in free space, makes contact like the
# insertion skills, then pushes steadily along the hole axis with a_z and no wiggle for 5 s. The trace's
# x_z, v_z and f_res_z are the estimator's inputs; `python -m skillspec.episode.estimator_noise` reads the
# steady tail of each phase (HoldFree, PushSteady) and derives the settings from their noise.
skillspec: 1
name: estimator_calibration
description: Free-space hold and steady axial push with the Table I impedance, to measure the estimator's input noise.
extends: insertion_common.yaml

primitives:
  HoldFree:                 # the approach target (the start pose) with Table I's stiffness
    type: Approach
    offset: [0.0, 0.0, -0.010]
    speed: 0.05
    stiffness_translational: $K_xyz
    stiffness_rotational: $K_r
  PushSteady:               # the insertion's push (a_z along the hole axis), lateral set point held
    type: Push
    stiffness_translational: $K_xyz
    stiffness_rotational: $K_r
    push_force: $a_z
    keep: axial

# success stays the insertion's (Inserted): a peg that slides in during the push ends the run early, and
# that seed has no steady push (the tool says so and uses the others)
failure:
  timeout: 14.0     # s: 5 s hold + contact (< 3 s at 10 mm/s) + 5 s push

tree:
  Sequence:
    - ForceSuccess:           # hold 5 s (the sag under the model error settles in ~2.5 s); KeepRunningUntilFailure
        - Timeout:            # re-commands the target every tick
            msec: 5000
            child: {KeepRunningUntilFailure: [HoldFree]}
    - Contact
    - ForceSuccess:
        - Timeout: {msec: 5000, child: PushSteady}
