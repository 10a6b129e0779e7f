<?xml version="1.0"?>
<package format="2">
  <name>esec_models</name>
  <version>0.1.0</version>
  <description>Robot and object models written by this project (SDFormat, primitive collision geometry).</description>
  <maintainer email="esec@example.invalid">esec-drake</maintainer>
  <license>BSD-3-Clause</license>
</package>
