// The firefleet sub-commands. Each takes the arguments after the sub-command name (argv[0] is
// "firefleet <name>") and returns the process exit status; errors are thrown as
// firefleet::Error or boost::program_options::error and reported by main().
#pragma once

namespace firefleet::tools {

int RunSim(int argc, char** argv);
int RunEval(int argc, char** argv);
int RunTable2(int argc, char** argv);
int RunLaunch(int argc, char** argv);
int RunCampaign(int argc, char** argv);
int RunDdsBench(int argc, char** argv);
int RunRender(int argc, char** argv);
int RunPlot(int argc, char** argv);
int RunRecord(int argc, char** argv);
int RunReplay(int argc, char** argv);
int RunMonitor(int argc, char** argv);
int RunTopic(int argc, char** argv);
int RunBridge(int argc, char** argv);
int RunTrain(int argc, char** argv);
int RunRobotsEval(int argc, char** argv);
int RunOccupancy(int argc, char** argv);
int RunRobotarium(int argc, char** argv);

}  // namespace firefleet::tools
