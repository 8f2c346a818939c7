<!-- expect: the root element must be <robot> -->
<world name="w"/>
