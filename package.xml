<?xml version="1.0" encoding="UTF-8" standalone="no" ?>
<package format="1" xmlns="https://wiki.freecad.org/Package_Metadata">
  <name>Cyclidic CAD</name>
  <description>Fabrication-aware architectural geometry: circular quad meshes, generalized cyclidic nets with creases as exact Dupin-cyclide NURBS, exact thick shells, planar panels, torsion-free beams and curved members.</description>
  <version>0.1.0</version>
  <date>2026-12-16</date>
  <maintainer email="cyclidic-cad@example.invalid">cyclidic_cad developers</maintainer>
  <license file="LICENSE">Apache-2.0</license>
  <!-- placeholder: set to the real public repository (and branch) when the addon is published;
       the Addon Manager needs a repository url with a branch, .invalid never resolves -->
  <url type="repository" branch="main">https://example.invalid/cyclidic_cad.git</url>
  <icon>workbench/freecad/cyclidic_wb/resources/icons/CyclidicWorkbench.svg</icon>
  <freecadmin>0.20.0</freecadmin>
  <depend type="python">numpy</depend>
  <depend type="python">scipy</depend>
  <content>
    <workbench>
      <name>Cyclidic CAD</name>
      <classname>CyclidicWorkbench</classname>
      <subdirectory>./workbench</subdirectory>
      <icon>freecad/cyclidic_wb/resources/icons/CyclidicWorkbench.svg</icon>
      <depend>Part</depend>
      <depend>Import</depend>
    </workbench>
  </content>
</package>
