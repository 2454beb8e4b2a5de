<?xml version="1.0" encoding="UTF-8"?>
<!-- Written by hand in BT.CPP's explicit form: nested SubTrees with literal and {key} remapping. -->
<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Control ID="Sequence" name="main_sequence">
      <Action ID="Approach" name="approach"/>
      <Action ID="Contact"/>
      <SubTree ID="InsertLoop" name="insert" attempts="3"/>
    </Control>
  </BehaviorTree>

  <BehaviorTree ID="InsertLoop">
    <Control ID="ReactiveFallback">
      <Condition ID="Inserted"/>
      <SubTree ID="AlignThenPush" tries="{attempts}" _autoremap="true"/>
    </Control>
  </BehaviorTree>

  <BehaviorTree ID="AlignThenPush">
    <Decorator ID="RetryUntilSuccessful" num_attempts="{tries}">
      <!-- compact children here: BT.CPP 4.8.2 rejects explicit-form children (<Action ID=...>,
           <Control ID=...>) directly under a ReactiveSequence ("Unknown node type: Action") -->
      <Control ID="ReactiveSequence">
        <Fallback>
          <Condition ID="Aligned"/>
          <Action ID="Wiggle"/>
        </Fallback>
        <Push/>
      </Control>
    </Decorator>
  </BehaviorTree>
</root>
