// Message types: every value that travels on a port has a registered name.
//
// Port types are compared by name, so a node in a plug-in and a node in the
// core agree on a type as long as they include the same declaration:
//
//   struct Scalar { double value = 0.0; };
//   GRASPFLOW_MESSAGE(Scalar, "Scalar");
//
// Messages are immutable once published and are passed as
// std::shared_ptr<const T>: fan-out never copies a cloud.
#pragma once

#include <string>

namespace graspflow {

/// Specialised by GRASPFLOW_MESSAGE for every message type.
template <class T>
struct MessageTraits;  // no definition: an undeclared type fails to compile

template <class T>
concept Message = requires { MessageTraits<T>::kName; };

/// Control-only port type: carries no value, only "this ran for the frame".
struct Trigger {};

/// What the mode gate emits on the port of the mode it chose.
struct GateDecision {
  std::string mode;         ///< name of the chosen mode
  int index = -1;           ///< position of the mode in the gate's list
  double confidence = 0.0;  ///< the mode rule's score, in [0, 1]
};

/// A plain number; used by the demo and test nodes.
struct Scalar {
  double value = 0.0;
};

}  // namespace graspflow

#define GRASPFLOW_MESSAGE(TYPE, NAME)                 \
  template <>                                         \
  struct graspflow::MessageTraits<TYPE> {             \
    static constexpr const char* kName = NAME;        \
  }

GRASPFLOW_MESSAGE(graspflow::Trigger, "Trigger");
GRASPFLOW_MESSAGE(graspflow::GateDecision, "GateDecision");
GRASPFLOW_MESSAGE(graspflow::Scalar, "Scalar");
