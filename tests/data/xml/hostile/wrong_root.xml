<?xml version="1.0"?>
<!-- a BT.CPP v3 style or foreign document -->
<tree>
  <BehaviorTree ID="M"><AlwaysSuccess/></BehaviorTree>
</tree>
