<?xml version="1.0"?>
<!DOCTYPE root [
  <!ENTITY % remote SYSTEM "file:///etc/passwd">
  %remote;
]>
<root BTCPP_format="4"><BehaviorTree ID="M"><AlwaysSuccess/></BehaviorTree></root>
