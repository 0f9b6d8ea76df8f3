  <joint name="${name}" type="revolute">${comment}
    <parent link="${parent}"/>
    <child link="${child}"/>
    <origin xyz="${xyz}" rpy="${rpy}"/>
    <axis xyz="${axis}"/>
    <limit lower="${lower}" upper="${upper}" effort="${effort}" velocity="${velocity}"/>${mimic}
  </joint>
