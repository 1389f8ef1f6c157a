#pragma once

// JUnit XML of a suite's results (DESIGN §5.9), in the form Jenkins, GitLab
// and GitHub test reporters read:
//   <testsuites name=SUITE tests= failures= errors=>
//     <testsuite name=METHOD tests= failures= errors= skipped="0">   one per method
//       <testcase name="corridor 0° 2 m" classname="SUITE.METHOD">  one per cell
//         <failure message=... type="bound">...</failure>         a violated bound
//         <error message=... type="run failed">...</error>        a run the method failed on
//       </testcase>
//       <testcase name="pooled" ...>                              when pooled bounds were checked
// The method entries are the filtering (track methods) and map entries.

#include <string>
#include <vector>

#include "scoring/bounds.h"
#include "scoring/run_score.h"

namespace monofrontier::report {

std::string JunitXml(const scoring::Results& results,
                     const std::vector<scoring::BoundCheck>& checks);

}  // namespace monofrontier::report
