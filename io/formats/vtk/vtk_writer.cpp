#include "io/formats/vtk/vtk_writer.hpp"

#include <string>

#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkXMLPolyDataWriter.h>

#include "io/guards/atomic_file.hpp"
#include "io/formats/solution/solution_file_detail.hpp"

namespace relrad {

void write_polydata(const std::filesystem::path& file, vtkPolyData* poly) {
  write_file_atomically(file, [&](const std::filesystem::path& temporary) {
    detail::VtkMessages messages;
    auto writer = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
    messages.observe(writer);
    writer->SetInputData(poly);
    writer->SetFileName(temporary.c_str());
    writer->SetDataModeToAppended();
    writer->EncodeAppendedDataOff();  // raw binary: a third smaller than base64, and faster
    writer->SetCompressorTypeToZLib();
    writer->SetHeaderTypeToUInt64();  // blocks over 4 GiB stay addressable
    writer->SetCompressionLevel(1);   // most of zlib's gain on float arrays, at a fraction of the time
    if (writer->Write() != 1 || !messages.errors.empty())
      throw OutputError("cannot write '" + file.string() + "': " +
                        (messages.errors.empty() ? std::string("the VTK writer failed")
                                                 : messages.errors.front()));
  });
}

}  // namespace relrad
