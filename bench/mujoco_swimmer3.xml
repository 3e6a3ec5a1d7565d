<!-- SPDX-License-Identifier: MIT -->
<!-- A three-link swimmer in a viscous medium, written for bench/swimmer_vs_mujoco.py in the
     spirit of the control suites' Swimmer: three capsules of 1 m (radius 0.1 m) in a chain on a planar root
     (two slides and a hinge), two hinge joints driven by motors, MuJoCo's inertia-box fluid
     model (density 4000, viscosity 0.1), no gravity, no contact, RK4 at dt = 0.01 s (the
     suites' step; the script also runs it at lighthill's 5e-4 s). -->
<mujoco model="swimmer3">
  <option timestep="0.01" integrator="RK4" density="4000" viscosity="0.1" gravity="0 0 0">
    <flag contact="disable"/>
  </option>
  <default>
    <geom type="capsule" size="0.1" rgba="0.8 0.6 0.4 1"/>
    <joint type="hinge" axis="0 0 1" range="-100 100" limited="true" damping="0"/>
    <motor ctrlrange="-1 1" ctrllimited="true"/>
  </default>
  <worldbody>
    <body name="link0" pos="0 0 0">
      <joint name="slide_x" type="slide" axis="1 0 0" limited="false"/>
      <joint name="slide_y" type="slide" axis="0 1 0" limited="false"/>
      <joint name="yaw" type="hinge" axis="0 0 1" limited="false"/>
      <geom fromto="0 0 0 1 0 0"/>
      <body name="link1" pos="1 0 0">
        <joint name="hinge1"/>
        <geom fromto="0 0 0 1 0 0"/>
        <body name="link2" pos="1 0 0">
          <joint name="hinge2"/>
          <geom fromto="0 0 0 1 0 0"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="hinge1" gear="150"/>
    <motor joint="hinge2" gear="150"/>
  </actuator>
</mujoco>
