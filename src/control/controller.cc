#include "control/controller.h"
