"""Robot file formats, one module per format (layer 1).

``toml_read`` / ``toml_write``: rpf robot files (``robots/*.toml``); ``urdf``: URDF
writer; ``opw``: OPW parameters and the moveit_opw_kinematics_plugin YAML. The public
names (``rpf.load_robot``, ``rpf.save``, ``rpf.to_urdf``, ``rpf.opw``) are re-exported
by ``rpf`` itself.
"""
