<!-- models/planar3r_rigid.toml in MJCF, written by hand for bench/bench_vs_mujoco.cpp: the same links,
     motor shafts (on the moving links) and motor cases (on the link ends), with the model's default
     parameter values; case0 sits on the ground and is left out. Gravity has the in-plane part
     g_plane = 9.81 that the bench sets on the robomill model too (and Kb = 0: no back-EMF damping,
     which MuJoCo would need as joint damping). fusestatic merges each shaft and case into its link,
     as the generator sums the bodies on one frame. -->
<mujoco model="planar3r_rigid">
  <compiler angle="radian" fusestatic="true"/>
  <option gravity="0 -9.81 -9.81" timestep="0.001" integrator="Euler">
    <flag contact="disable" constraint="disable"/>
  </option>
  <worldbody>
    <body name="link1" pos="0 0 0">
      <joint name="q0" type="hinge" axis="0 0 1"/>
      <inertial pos="0.5 0 0" mass="117" diaginertia="0.43875 9.969375 9.969375"/>
      <body name="shaft0" pos="0 0 0">
        <inertial pos="0 0 0" mass="1" diaginertia="0.0062 0.0062 0.003"/>
      </body>
      <body name="case1" pos="1 0 0">
        <inertial pos="0 0 0" mass="17" diaginertia="0.0995 0.0995 0.0359"/>
      </body>
      <body name="link2" pos="1 0 0">
        <joint name="q1" type="hinge" axis="0 0 1"/>
        <inertial pos="0.34 0 0" mass="119.34" diaginertia="0.447525 4.8223305000000005 4.8223305000000005"/>
        <body name="shaft1" pos="0 0 0">
          <inertial pos="0 0 0" mass="1" diaginertia="0.0062 0.0062 0.003"/>
        </body>
        <body name="case2" pos="0.68 0 0">
          <inertial pos="0 0 0" mass="17" diaginertia="0.0995 0.0995 0.0359"/>
        </body>
        <body name="link3" pos="0.68 0 0">
          <joint name="q2" type="hinge" axis="0 0 1"/>
          <inertial pos="0.075 0 0" mass="16.23" diaginertia="0.042274439999999996 0.05156846999999999 0.05156846999999999"/>
          <body name="shaft2" pos="0 0 0">
            <inertial pos="0 0 0" mass="1" diaginertia="0.0062 0.0062 0.003"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
