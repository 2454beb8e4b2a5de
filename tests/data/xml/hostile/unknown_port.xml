<root BTCPP_format="4">
  <BehaviorTree ID="M">
    <Sequence>
      <Approach
         speeed="0.02"/>
    </Sequence>
  </BehaviorTree>
</root>
