<?xml version="1.0"?>
<!-- Lets Drake resolve package://mpdrake/... URLs to this folder (models/). -->
<package format="2">
  <name>mpdrake</name>
  <version>0.1.0</version>
  <description>Robot models used by mpdrake (movement primitives as Drake systems).</description>
  <maintainer email="mpdrake@example.invalid">mpdrake developers</maintainer>
  <license>BSD-3-Clause</license>
</package>
