<?xml version="1.0" encoding="UTF-8"?>
<!-- Skytopia over a network: every host of the domain uses this file (CYCLONEDDS_URI). Cyclone picks
     the machine's first multicast-capable interface; name one instead, for example
     <NetworkInterface name="eth0"/>. Where the network has no multicast (many clouds), list the
     hosts as unicast peers and turn multicast off:
       <AllowMulticast>false</AllowMulticast> under General, and under Discovery
       <Peers><Peer address="10.0.0.11"/><Peer address="10.0.0.12"/></Peers>
       <ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>50</MaxAutoParticipantIndex> -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface autodetermine="true" priority="default" multicast="default"/>
      </Interfaces>
      <AllowMulticast>default</AllowMulticast>
      <MaxMessageSize>65500B</MaxMessageSize>
    </General>
    <Tracing>
      <Verbosity>warning</Verbosity>
      <OutputFile>stderr</OutputFile>
    </Tracing>
  </Domain>
</CycloneDDS>
