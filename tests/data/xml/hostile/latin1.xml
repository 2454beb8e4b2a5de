<?xml version="1.0" encoding="ISO-8859-1"?>
<root BTCPP_format="4"><BehaviorTree ID="M"><AlwaysSuccess/></BehaviorTree></root>
