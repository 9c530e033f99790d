<?xml version="1.0" encoding="UTF-8"?>
<mime-info xmlns="http://www.freedesktop.org/standards/shared-mime-info">
  <mime-type type="application/x-burrow-project">
    <comment>Burrow project</comment>
    <sub-class-of type="application/x-hdf5"/>
    <generic-icon name="org.burrow.Burrow"/>
    <glob pattern="*.burrow" weight="80"/>
  </mime-type>
</mime-info>
