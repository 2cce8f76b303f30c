// Test entry point: after every test, any GL error that KHR_debug reported during it becomes a
// failure of that test, so a GL misuse can never pass silently.
#include <gtest/gtest.h>

#include "test_util.h"

namespace {

class GlErrorListener : public ::testing::EmptyTestEventListener {
    void OnTestEnd(const ::testing::TestInfo&) override {
        if (!brickray::test::hasContext()) return;
        for (const std::string& message : brickray::test::context().takeDebugErrors())
            ADD_FAILURE() << "GL error reported through KHR_debug: " << message;
    }
};

}  // namespace

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    ::testing::UnitTest::GetInstance()->listeners().Append(new GlErrorListener);
    return RUN_ALL_TESTS();
}
