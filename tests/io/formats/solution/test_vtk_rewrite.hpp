// Test helper: a solution file read and saved again by VTK after an edit, as another program
// (ParaView, a script) could.
#pragma once

#include <filesystem>
#include <functional>

#include <gtest/gtest.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>

namespace relrad::test {

/// Read in, let edit change the data set, write it to out in raw appended data (as relrad
/// writes and ParaView saves: relrad refuses base64 text arrays).
inline void rewrite_solution(const std::filesystem::path& in, const std::filesystem::path& out,
                             const std::function<void(vtkPolyData*)>& edit) {
  auto reader = vtkSmartPointer<vtkXMLPolyDataReader>::New();
  reader->SetFileName(in.c_str());
  reader->Update();
  vtkSmartPointer<vtkPolyData> poly = reader->GetOutput();
  edit(poly);
  auto writer = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
  writer->SetInputData(poly);
  writer->SetFileName(out.c_str());
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  ASSERT_EQ(writer->Write(), 1) << out;
}

}  // namespace relrad::test
