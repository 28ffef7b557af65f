<?xml version="1.0"?>
<package format="2">
  <name>drake_grasp</name>
  <version>0.1.0</version>
  <description>Models of drake_grasp: the Utah/MIT hand, a four-joint arm, a table and the catalog objects as prisms.</description>
  <maintainer email="drake_grasp@localhost">drake_grasp</maintainer>
  <license>BSD-3-Clause</license>
</package>
