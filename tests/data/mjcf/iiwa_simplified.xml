<!-- tests/data/urdf/iiwa_simplified.urdf (rbd-benchmarks' simplified KUKA LBR iiwa) in MJCF, for
     bench/bench_vs_mujoco.cpp and tests/mujoco/iiwa_vs_mujoco_test.cpp: each URDF joint a body at the
     joint's origin (URDF's fixed-axis roll-pitch-yaw is MuJoCo's extrinsic "XYZ" sequence) with a
     hinge about its axis and the child link's inertial (all off-diagonal products are 0 there).
     Written from the URDF's elements one to one by a few lines of Python (no value changed); no joint
     damping, armature or limits (the URDF's limits are not dynamics), no geoms, contacts off. -->
<mujoco model="iiwa_simplified">
  <compiler angle="radian" eulerseq="XYZ"/>
  <option gravity="0 0 -9.81" timestep="0.001" integrator="Euler">
    <flag contact="disable" constraint="disable"/>
  </option>
  <worldbody>
      <body name="lbr_iiwa_link_1" pos="0.0 0.0 0.1575" euler="0.0 -0.0 0.0">
        <joint name="lbr_iiwa_joint_1" type="hinge" axis="0.0 0.0 1.0"/>
        <inertial pos="0.0 -0.03 0.12" mass="4.0" diaginertia="0.1 0.09000000000000001 0.02"/>
          <body name="lbr_iiwa_link_2" pos="0.0 0.0 0.2025" euler="1.57079632679 0.0 -3.1415926535895866">
            <joint name="lbr_iiwa_joint_2" type="hinge" axis="0.0 0.0 1.0"/>
            <inertial pos="0.0003 0.059 0.042" mass="4.0" diaginertia="0.05 0.018 0.044"/>
              <body name="lbr_iiwa_link_3" pos="0.0 0.2045 0.0" euler="1.57079632679 0.0 -3.1415926535895866">
                <joint name="lbr_iiwa_joint_3" type="hinge" axis="0.0 0.0 1.0"/>
                <inertial pos="0.0 0.03 0.13" mass="3.0" diaginertia="0.08000000000000002 0.07500000000000001 0.01"/>
                  <body name="lbr_iiwa_link_4" pos="0.0 0.0 0.2155" euler="1.57079632679 0.0 0.0">
                    <joint name="lbr_iiwa_joint_4" type="hinge" axis="0.0 0.0 1.0"/>
                    <inertial pos="0.0 0.067 0.034" mass="2.7" diaginertia="0.03 0.009999999999999998 0.029"/>
                      <body name="lbr_iiwa_link_5" pos="0.0 0.1845 0.0" euler="1.5707963267997933 -2.0682310711021444e-13 -3.141592653589793">
                        <joint name="lbr_iiwa_joint_5" type="hinge" axis="0.0 0.0 1.0"/>
                        <inertial pos="0.0001 0.021 0.07599999999999998" mass="1.7" diaginertia="0.019999999999999997 0.018 0.005"/>
                          <body name="lbr_iiwa_link_6" pos="0.0 0.0 0.2155" euler="1.57079632679 0.0 0.0">
                            <joint name="lbr_iiwa_joint_6" type="hinge" axis="0.0 0.0 1.0"/>
                            <inertial pos="0.0 0.0006 0.0004" mass="1.8" diaginertia="0.005 0.0036 0.0047"/>
                              <body name="lbr_iiwa_link_7" pos="0.0 0.081 0.0" euler="1.5707963267997933 -2.0682310711021444e-13 -3.141592653589793">
                                <joint name="lbr_iiwa_joint_7" type="hinge" axis="0.0 0.0 1.0"/>
                                <inertial pos="0.0 0.0 0.02" mass="0.3" diaginertia="0.001 0.001 0.001"/>
                              </body>
                          </body>
                      </body>
                  </body>
              </body>
          </body>
      </body>
  </worldbody>
</mujoco>
