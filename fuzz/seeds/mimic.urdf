<robot name="m"><material name="red"><color rgba="1 0 0 1"/></material>
<link name="a"><visual><geometry><box size="1 2 3"/></geometry><material name="red"/></visual></link>
<link name="b"><inertial><origin xyz="0 0 1" rpy="0 0.5 0"/><mass value="2"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial><collision><geometry><sphere radius="0.1"/></geometry></collision></link>
<link name="c"/>
<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
<joint name="j2" type="prismatic"><parent link="b"/><child link="c"/><origin xyz="1 0 0" rpy="0.1 0.2 0.3"/><mimic joint="j1" multiplier="2" offset="0.1"/></joint>
</robot>
