// The viewer's interactive page in headless Chromium: the overlay after the first frame (beta,
// gamma, D at the centre from the URL's pose), the warning beyond the solution's max_beta, and
// bad URL parameters shown as a message instead of a picture.
#include <gtest/gtest.h>

#include <filesystem>

#include "browser.hpp"

namespace relrad::web_test {
namespace {

std::string viewer_url(const std::string& query) {
  const auto vtp = solved_example("cornell_box/cornell_box_blackbody.json");
  return "file://" + std::filesystem::absolute(exported_viewer(vtp) / "index.html").string() + "?" + query;
}

TEST(ViewerPage, OverlayShowsBetaGammaAndDopplerAtTheCentre) {
  // beta 0.5 along the view: gamma = 1/sqrt(0.75) = 1.1547, D = gamma (1 - 0.5) = 0.57735.
  const std::string dom =
      open_page_dom(viewer_url("size=96x64&pos=0.278,0.273,-0.8&forward=0,0,1&up=0,1,0&beta=0,0,0.5"), 96, 64);
  EXPECT_NE(dom.find("beta 0.500  gamma 1.155  D(centre) 0.5774"), std::string::npos) << dom.substr(0, 3000);
  EXPECT_NE(dom.find("mode full  exposure"), std::string::npos);
  EXPECT_EQ(dom.find("beyond the solution"), std::string::npos);
  EXPECT_EQ(dom.find("<pre id=\"relrad-error\""), std::string::npos);
}

TEST(ViewerPage, WarnsBeyondTheSolutionsMaxBeta) {
  const std::string dom = open_page_dom(viewer_url("size=96x64&beta=0,0,0.95&mode=doppler"), 96, 64);
  EXPECT_NE(dom.find("beyond the solution's max_beta 0.900"), std::string::npos) << dom.substr(0, 3000);
  EXPECT_NE(dom.find("mode doppler"), std::string::npos);
}

TEST(ViewerPage, BadUrlParametersAreReported) {
  EXPECT_NE(open_page_dom(viewer_url("mode=bogus"), 96, 64).find("URL parameter mode"), std::string::npos);
  EXPECT_NE(open_page_dom(viewer_url("beta=0,0,1.2"), 96, 64).find("|beta| must be &lt; 1"), std::string::npos);
  EXPECT_NE(open_page_dom(viewer_url("pos=1,2"), 96, 64).find("URL parameter pos"), std::string::npos);
}

}  // namespace
}  // namespace relrad::web_test
