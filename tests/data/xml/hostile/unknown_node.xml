<root BTCPP_format="4">
  <BehaviorTree ID="M">
    <Sequence>
      <Approach/>
      <Aligend/>
    </Sequence>
  </BehaviorTree>
</root>
