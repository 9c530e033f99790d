<?xml version="1.0" encoding="UTF-8"?>
<component type="desktop-application">
  <id>org.burrow.Burrow</id>
  <metadata_license>CC0-1.0</metadata_license>
  <project_license>MIT</project_license>
  <name>Burrow</name>
  <summary>Grain-resolved mechanics of ant tunnelling from time-lapse X-ray CT</summary>
  <description>
    <p>
      Burrow turns time-lapse X-ray CT scans of sand in which ants dig into grain-resolved
      mechanics: it segments every grain into a level-set avatar, finds the grains the ants
      remove, fits and measures the tunnels, re-runs the excavation in a level-set discrete
      element simulation with moisture cohesion, and shows force chains, cross sections and
      an ant's-eye flythrough.
    </p>
  </description>
  <launchable type="desktop-id">org.burrow.Burrow.desktop</launchable>
  <provides>
    <binary>burrow</binary>
    <binary>burrow-cli</binary>
    <mediatype>application/x-burrow-project</mediatype>
  </provides>
  <categories>
    <category>Science</category>
    <category>Physics</category>
  </categories>
  <screenshots>
    <screenshot type="default">
      <caption>A generated sample in the main window</caption>
      <image>https://example.invalid/burrow/docs/images/main-window.png</image>
    </screenshot>
  </screenshots>
  <releases>
    <release version="0.1.0" date="2026-12-13"/>
  </releases>
  <content_rating type="oars-1.1"/>
</component>
