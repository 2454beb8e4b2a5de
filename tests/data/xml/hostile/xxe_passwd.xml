<?xml version="1.0" encoding="UTF-8"?>
<!DOCTYPE root [
  <!ENTITY secret SYSTEM "file:///etc/passwd">
]>
<root BTCPP_format="4">
  <Skill name="&secret;"/>
  <BehaviorTree ID="M"><AlwaysSuccess name="&secret;"/></BehaviorTree>
</root>
