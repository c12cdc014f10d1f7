"""The scenario GUI: a local web page (static/) served by GuiServer (server.py), by node
scenario_gui on a ROS master or by `python -m rosplan_multirobot.gui` without one."""
