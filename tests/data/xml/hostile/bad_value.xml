<root BTCPP_format="4">
  <Skill name="bad_value">
    <Parameters>
      <Parameter name="K" value="5000" min="100" max="2000" unit="N/m"/>
    </Parameters>
  </Skill>
  <BehaviorTree ID="M">
    <Repeat num_cycles="three">
      <AlwaysSuccess/>
    </Repeat>
  </BehaviorTree>
</root>
