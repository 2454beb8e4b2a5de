<root BTCPP_format="4">
  <BehaviorTree ID="M">
    <Sequence>
      <AlwaysSuccess/>
  </BehaviorTree>
</root>
