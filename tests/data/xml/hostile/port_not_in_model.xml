<root BTCPP_format="4">
  <BehaviorTree ID="M">
    <Sequence>
      <Action ID="Approach"/>
      <Gripper force="20" width="0.01"/>
    </Sequence>
  </BehaviorTree>
  <TreeNodesModel>
    <Action ID="Gripper">
      <input_port name="width" type="double">opening</input_port>
    </Action>
  </TreeNodesModel>
</root>
