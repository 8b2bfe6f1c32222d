<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS participant profile for a graph on one machine (the simulation, the experiments,
  a robot's nodes on its own computer): every participant announces itself every 0.2 s
  instead of Fast DDS's default period. A participant that misses a peer's answer to its
  first announcements otherwise waits for the next periodic one before it matches, which
  made a restarted controller's first joint state come 1-3 s after its start in about half
  of the starts (docs/start_and_load.md). The lease (how long a silent participant is kept)
  stays Fast DDS's default. Use: FASTRTPS_DEFAULT_PROFILES_FILE=<this file> for every
  process of the graph; the package's launchers set it where it is not set already.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="shape_compliance_localhost" is_default_profile="true">
    <rtps>
      <builtin>
        <discovery_config>
          <leaseAnnouncement>
            <sec>0</sec>
            <nanosec>200000000</nanosec>
          </leaseAnnouncement>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
</profiles>
