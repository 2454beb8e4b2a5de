<?xml version="1.0"?>
<!DOCTYPE root SYSTEM "http://example.com/evil.dtd">
<root BTCPP_format="4"><BehaviorTree ID="M"><AlwaysSuccess/></BehaviorTree></root>
