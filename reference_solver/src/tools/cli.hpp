#pragma once
namespace dem2d {
int cli_main(int argc, char** argv);
}
