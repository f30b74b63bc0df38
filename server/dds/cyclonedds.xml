<?xml version="1.0" encoding="UTF-8"?>
<!-- Skytopia's default Cyclone DDS configuration: every participant on this machine, over the
     loopback interface. Cyclone 0.10 does not use multicast on `lo` unless told to, and without it
     discovery reaches only the ~10 participants its unicast port scan covers; so multicast is set
     explicitly here. To reach other hosts, point CYCLONEDDS_URI at cyclonedds-network.xml (or
     your own file) on every machine; see docs/dds.md, "Configuration". -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo" multicast="true"/>
      </Interfaces>
      <AllowMulticast>true</AllowMulticast>
      <MaxMessageSize>65500B</MaxMessageSize>
    </General>
    <Tracing>
      <Verbosity>warning</Verbosity>
      <OutputFile>stderr</OutputFile>
    </Tracing>
  </Domain>
</CycloneDDS>
